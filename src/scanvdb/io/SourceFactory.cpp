#include <scanvdb/core/FileName.h>
#include <scanvdb/io/SourceFactory.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/io/NiftiReader.h>
#include <scanvdb/io/NrrdReader.h>
#include <scanvdb/io/StackReader.h>

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;

namespace scanvdb::io {

std::unique_ptr<VolumeSource> openSource(const SourceOptions& options) {
    const auto& inputs = options.inputs;
    if (inputs.empty())
        throw Error("", "no input given");
    for (const auto& in : inputs)
        core::requireReadable(in, /*allowDirectory=*/true);
    const bool single = inputs.size() == 1;
    const bool directory = single && fs::is_directory(inputs[0]);

    // Checked first: every other kind of input would ignore it.
    if (options.volume >= 0 && !(single && !directory && isNiftiName(inputs[0])))
        throw ParameterError("volume", "only applies to a 4D NIfTI file", inputs[0]);
    if (options.raw) {
        if (!single || directory)
            throw ParameterError("raw", "a raw volume is exactly one file", inputs[0]);
        if (options.isMosaic())
            throw ParameterError("raw", "a raw layout and a mosaic layout exclude each other",
                                 inputs[0]);
        return std::make_unique<RawReader>(inputs[0], *options.raw);
    }
    if (single && !directory && core::lowerExtension(inputs[0]) == ".den") {
        return std::make_unique<RawReader>(inputs[0], readDenHeader(inputs[0]), "den");
    }
    if (single && !directory && isNiftiName(inputs[0])) {
        if (options.isMosaic())
            throw ParameterError("mosaic", "a NIfTI volume has no tile layout", inputs[0]);
        return std::make_unique<NiftiReader>(inputs[0], options.volume);
    }
    if (single && !directory && isNrrdName(inputs[0])) {
        if (options.isMosaic())
            throw ParameterError("mosaic", "a NRRD volume has no tile layout", inputs[0]);
        return std::make_unique<NrrdReader>(inputs[0]);
    }
    if (single && (directory ? holdsDicom(inputs[0]) : isDicomFile(inputs[0]))) {
        if (options.isMosaic())
            throw ParameterError("mosaic", "a DICOM series has no tile layout", inputs[0]);
        return std::make_unique<DicomReader>(inputs[0], options.dicom);
    }
    if (options.isMosaic()) {
        if (!single || directory)
            throw Error(inputs[0], "a mosaic is one image file");
        return std::make_unique<MosaicReader>(inputs[0], options.mosaic, options.channel);
    }
    if (single && !directory)
        throw ParameterError("mosaic",
                             "one image is read as a mosaic and needs its tile size or tile grid; "
                             "a stack is a directory or several slice files",
                             inputs[0]);
    return std::make_unique<StackReader>(listStackFiles(inputs), options.channel);
}

} // namespace scanvdb::io
