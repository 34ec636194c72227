#include <scanvdb/io/SourceFactory.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/io/AtomicOutput.h>
#include <scanvdb/io/StackReader.h>

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace scanvdb::io {

namespace {

bool hasExtension(const std::string& path, const std::string& ext)
{
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e == ext;
}

} // namespace

std::unique_ptr<VolumeSource> openSource(const SourceOptions& options)
{
    const auto& inputs = options.inputs;
    if (inputs.empty()) throw Error("", "no input given");
    for (const auto& in : inputs) requireReadable(in, /*allowDirectory=*/true);
    const bool single = inputs.size() == 1;
    const bool directory = single && fs::is_directory(inputs[0]);

    if (options.raw) {
        if (!single || directory) throw Error(inputs[0], "--raw needs exactly one file");
        if (options.isMosaic()) throw Error(inputs[0], "--raw and mosaic tile options exclude each other");
        return std::make_unique<RawReader>(inputs[0], *options.raw);
    }
    if (single && !directory && hasExtension(inputs[0], ".den")) {
        return std::make_unique<RawReader>(inputs[0], readDenHeader(inputs[0]), "den");
    }
    if (options.isMosaic()) {
        if (!single || directory) throw Error(inputs[0], "a mosaic is one image file");
        return std::make_unique<MosaicReader>(inputs[0], options.mosaic, options.channel);
    }
    if (single && !directory)
        throw Error(inputs[0], "one image needs --tile WxH or --tiles COLSxROWS (a mosaic); "
                               "for a stack give a directory or several slice files");
    return std::make_unique<StackReader>(listStackFiles(inputs), options.channel);
}

} // namespace scanvdb::io
