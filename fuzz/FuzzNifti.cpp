/// NIfTI-1/-2 and Analyze volumes: the first byte chooses how the rest becomes files (bits 0-1:
/// 0 a .nii as given, 1 a .nii.gz this target compresses, so that the mutations reach the
/// header inside the gzip stream, 2 a .nii.gz as given, 3 a .hdr/.img pair split at the
/// kNextFile mark) and the time point to read (bits 2-3: -1, the file must be 3D, to 2).

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    if (size < 1)
        return 0;
    const int mode = data[0] & 3;
    io::SourceOptions options;
    options.volume = ((data[0] >> 2) & 3) - 1;
    ++data, --size;
    std::string path;
    if (mode == 0) {
        path = fuzz::writeScratch("volume.nii", data, size);
    } else if (mode == 1) {
        path = fuzz::writeScratchGzip("volume.nii.gz", data, size);
    } else if (mode == 2) {
        path = fuzz::writeScratch("volume.nii.gz", data, size);
    } else {
        const auto parts = fuzz::splitParts(data, size, 2);
        const std::string& img = parts.size() > 1 ? parts[1] : std::string();
        path = fuzz::writeScratch(
            "volume.hdr", reinterpret_cast<const std::uint8_t*>(parts[0].data()), parts[0].size());
        fuzz::writeScratch("volume.img", reinterpret_cast<const std::uint8_t*>(img.data()),
                           img.size());
    }
    options.inputs = {path};
    try {
        fuzz::readAll(*io::openSource(options));
    } catch (const Error&) {
    }
    return 0;
}
