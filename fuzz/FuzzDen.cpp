/// VolPack .den files: the input is the whole file (header and samples).

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/RawReader.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    const std::string path = fuzz::writeScratch("volume.den", data, size);
    try {
        io::RawReader reader(path, io::readDenHeader(path), "den");
        fuzz::readAll(reader);
    } catch (const Error&) {
    }
    return 0;
}
