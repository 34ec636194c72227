/// The .vdb checks: whatever checkVdbBytes() accepts, OpenVDB must read without a crash, an
/// unbounded allocation or an error other than scanvdb::Error; and scanvdb then looks for
/// non-finite values as `info` and `render` do. Whatever the structure check alone accepts,
/// the outline read (delayed loading, no leaf decoded) must read the same way; and the float
/// grid `render` reads, its leaves decoded one by one on first touch where the file records
/// its range (delayed loading), must read as safely.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/NonFinite.h>
#include <scanvdb/volume/ValueRange.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    openvdb::initialize();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    // The structure alone, and the outline read (`info` of a large file) that relies on it.
    bool structure = true;
    try {
        store::checkVdbBytes(data, size, "fuzz.vdb", store::VdbCheckDepth::Structure);
    } catch (const Error&) {
        structure = false;
    }
    const std::string path = fuzz::writeScratch("fuzz.vdb", data, size);
    if (structure) {
        try {
            store::readVdbOutline(path);
        } catch (const Error&) {
        }
    }
    try {
        store::checkVdbBytes(data, size, "fuzz.vdb");
    } catch (const Error&) {
        return 0;
    }
    try {
        for (const auto& grid : store::readVdb(path))
            if (grid)
                volume::findNonFinite(*grid);
    } catch (const Error&) {
    }
    try {
        const store::FloatGridRead read = store::readVdbFloatGrid(path);
        volume::scanValues(*read.grid); // touches every leaf: each decodes from the mapping
    } catch (const Error&) {
    }
    return 0;
}
