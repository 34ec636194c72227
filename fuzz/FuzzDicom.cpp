/// DICOM series: the first byte holds the options (bit 0: fill gaps; bit 1: read the folder
/// even for one file; bit 2: read the second series), the rest is up to 16 files split at
/// kNextFile marks, each written after the 128-byte preamble (so a part that starts with
/// "DICM" is a DICOM file, any other is a file the series ignores). One file is read as a file,
/// several as a folder, through openSource as `convert` opens them.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    namespace fs = std::filesystem;
    if (size < 1)
        return 0;
    io::SourceOptions options;
    options.dicom.allowGaps = data[0] & 1;
    const bool folder = data[0] & 2;
    if (data[0] & 4)
        options.dicom.series = "2";
    const auto parts = fuzz::splitParts(data + 1, size - 1, 16);
    const fs::path dir = fuzz::scratchDir() / "series";
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::string bytes = std::string(128, '\0') + parts[i];
        const std::string file = (dir / ("IM" + std::to_string(i))).string();
        std::FILE* f = std::fopen(file.c_str(), "wb");
        if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size())
            std::abort();
        std::fclose(f);
    }
    options.inputs = {parts.size() == 1 && !folder ? (dir / "IM0").string() : dir.string()};
    try {
        fuzz::readAll(*io::openSource(options));
    } catch (const Error&) {
    }
    return 0;
}
