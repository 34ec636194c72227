/// The .vdb checks: whatever checkVdbBytes() accepts, OpenVDB must read without a crash, an
/// unbounded allocation or an error other than scanvdb::Error; and scanvdb then looks for
/// non-finite values as `info` and `render` do.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/NonFinite.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    openvdb::initialize();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    try {
        store::checkVdbBytes(data, size, "fuzz.vdb");
    } catch (const Error&) {
        return 0;
    }
    try {
        const std::string path = fuzz::writeScratch("fuzz.vdb", data, size);
        for (const auto& grid : store::readVdb(path))
            if (grid)
                volume::findNonFinite(*grid);
    } catch (const Error&) {
    }
    return 0;
}
