/// @file MergeCommand.cpp
/// @brief `scanvdb merge`: the slabs of a split conversion (`convert --slab K/N`) to the grid
/// one conversion would have made.

#include "Commands.h"
#include "OptionParsing.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/core/Version.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/Slab.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace scanvdb::cli {

namespace {

struct MergeOptions {
    std::vector<std::string> parts;
    std::string output;
    store::Compression compression = store::Compression::Blosc;
    bool force = false;
};

void run(const MergeOptions& o) {
    store::requireCompression(o.compression);
    if (std::filesystem::path(o.output).extension() != ".vdb")
        throw Error(o.output, "the output must be a .vdb file");
    core::OutputSet outputs(o.force);
    for (const std::string& path : o.parts)
        outputs.protectInput(path);
    core::PendingOutput& out = outputs.add(o.output);
    std::vector<volume::SlabPart> parts;
    for (const std::string& path : o.parts) {
        const openvdb::GridPtrVec grids = store::readVdb(path);
        if (grids.size() != 1)
            throw Error(path, "holds " + std::to_string(grids.size()) +
                                  " grids; a slab holds one density grid");
        parts.push_back({path, store::findFloatGrid(grids, "", path)});
    }
    const openvdb::FloatGrid::Ptr grid = volume::mergeSlabs(parts);
    openvdb::MetaMap fileMeta;
    fileMeta.insertMeta("creator", openvdb::StringMetadata(std::string("scanvdb ") + kVersion));
    store::writeVdb(out, {grid}, fileMeta, o.compression);
    outputs.commit();
    std::printf("%zu slabs -> %s: grid '%s', %llu active voxels\n", parts.size(), o.output.c_str(),
                grid->getName().c_str(), (unsigned long long)grid->activeVoxelCount());
}

} // namespace

void addMergeCommand(CLI::App& app) {
    auto opts = std::make_shared<MergeOptions>();
    CLI::App* cmd = app.add_subcommand(
        "merge", "Merge the slabs of a split conversion (convert --slab K/N) into the grid one "
                 "conversion makes");
    cmd->footer("Example:\n  for k in 0 1 2; do scanvdb convert slices/ --slab $k/3 -o "
                "parts/p$k.vdb; done\n  scanvdb merge parts/*.vdb -o whole.vdb");
    MergeOptions& o = *opts;
    cmd->add_option("parts", o.parts, "Every slab's .vdb, in any order")->required();
    cmd->add_option("-o,--output", o.output, "Output .vdb file")->required();
    addEnumOption(cmd, "--compression", o.compression, store::kCompressionNames,
                  "VDB compression (as convert's)");
    cmd->add_flag("-f,--force", o.force, "Overwrite an existing output");
    cmd->callback([opts]() { run(*opts); });
}

} // namespace scanvdb::cli
