/// NRRD volumes: the first byte chooses the files (bit 0: a detached header volume.nhdr, else
/// an attached volume.nrrd; bit 1: this target gzips the data part, so that the mutations reach
/// the samples of a gzip encoding). The rest is the header, then, after a kNextFile mark, the
/// data: appended to the header of a .nrrd, or the data file data.raw of a .nhdr (whose header
/// names it). Without a mark the rest is the whole file as given.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    if (size < 1)
        return 0;
    const bool detached = data[0] & 1, gzip = data[0] & 2;
    ++data, --size;
    const auto parts = fuzz::splitParts(data, size, 2);
    const std::string name = detached ? "volume.nhdr" : "volume.nrrd";
    std::string header = parts[0];
    if (parts.size() > 1) {
        std::string samples = parts[1];
        if (gzip) {
            const std::string gz = fuzz::writeScratchGzip(
                "data.gz", reinterpret_cast<const std::uint8_t*>(samples.data()), samples.size());
            std::FILE* f = std::fopen(gz.c_str(), "rb");
            samples.clear();
            for (int c; f && (c = std::fgetc(f)) != EOF;)
                samples += char(c);
            if (f)
                std::fclose(f);
        }
        if (detached)
            fuzz::writeScratch("data.raw", reinterpret_cast<const std::uint8_t*>(samples.data()),
                               samples.size());
        else
            header += samples;
    }
    io::SourceOptions options;
    options.inputs = {fuzz::writeScratch(name, reinterpret_cast<const std::uint8_t*>(header.data()),
                                         header.size())};
    try {
        fuzz::readAll(*io::openSource(options));
    } catch (const Error&) {
    }
    return 0;
}
