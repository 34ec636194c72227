/// One image through OIIO as ImageFile reads mosaic and stack slices: the first byte picks the
/// file name's extension (OIIO chooses its reader by it first; byte % 6) and whether the image
/// is read as the density reads it or as the colour pass does (R, G and B planes, as bytes
/// for an 8-bit image; byte / 6 odd), the rest is the file.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/ImageFile.h>

#include <OpenImageIO/imageio.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    OIIO::attribute("threads", 1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    if (size < 1)
        return 0;
    static const char* const kExtensions[] = {".png", ".tif", ".jpg", ".bmp", ".gif", ".exr"};
    constexpr std::size_t kCount = sizeof(kExtensions) / sizeof(*kExtensions);
    const char* ext = kExtensions[data[0] % kCount];
    const io::ChannelChoice channel =
        (data[0] / kCount) % 2 ? io::ChannelChoice::Rgb : io::ChannelChoice::Auto;
    const std::string path = fuzz::writeScratch(std::string("slice") + ext, data + 1, size - 1);
    try {
        io::ImageFile image(path, channel);
        const std::size_t channels = std::size_t(io::channelCount(channel));
        if (std::size_t(image.width()) * std::size_t(image.height()) > fuzz::kMaxSamples / channels)
            return 0;
        // An 8-bit image read for its colour decodes to bytes, as the colour pass reads it.
        const bool bytes =
            channel == io::ChannelChoice::Rgb && image.type() == io::SampleType::UInt8;
        const std::size_t samples = std::size_t(image.width()) * 16 * channels;
        std::vector<float> rows(bytes ? 0 : samples);
        std::vector<std::uint8_t> byteRows(bytes ? samples : 0);
        for (int y = 0; y < image.height(); y += 16) {
            const int n = std::min(16, image.height() - y);
            if (bytes)
                image.readRows(y, n, byteRows.data());
            else
                image.readRows(y, n, rows.data());
        }
    } catch (const Error&) {
    }
    return 0;
}
