/// A slice mosaic through openSource(): the first four bytes choose the layout (tile size or
/// tile counts, slice count), the rest is a PNG or TIFF file.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

#include <OpenImageIO/imageio.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    OIIO::attribute("threads", 1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    if (size < 5)
        return 0;
    io::SourceOptions options;
    const bool byCount = data[0] & 1;
    const char* ext = (data[0] & 2) ? ".tif" : ".png";
    if (byCount) {
        options.mosaic.columns = data[1] % 17;
        options.mosaic.rows = data[2] % 17;
    } else {
        options.mosaic.tileWidth = data[1];
        options.mosaic.tileHeight = data[2];
    }
    options.mosaic.slices = data[3] % 33;
    options.mosaic.gutter = (data[0] >> 2) % 4;
    options.inputs = {fuzz::writeScratch(std::string("mosaic") + ext, data + 4, size - 4)};
    try {
        auto source = io::openSource(options);
        fuzz::readAll(*source);
    } catch (const Error&) {
    }
    return 0;
}
