/// @file InfoCommand.cpp
/// @brief `scanvdb info`: what a .vdb file holds, as text or JSON.

#include "Commands.h"

#include <scanvdb/io/DicomReader.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/NonFinite.h>

#include <openvdb/tools/Statistics.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace scanvdb::cli {

namespace {

struct InfoOptions {
    std::string input;
    bool json = false;
    bool full = false, quick = false;
};

/// Files up to this size are read whole by default (every byte checked, the checksum verified,
/// the values scanned); larger ones get the outline read, which reads only their topology.
constexpr std::uintmax_t kWholeReadBytes = std::uintmax_t(256) << 20;

/// Value range of scalar grids (active values and tiles), null for other types.
template <typename GridT> bool scalarRange(const openvdb::GridBase& base, double& lo, double& hi) {
    const auto* grid = dynamic_cast<const GridT*>(&base);
    if (!grid)
        return false;
    if (grid->tree().activeVoxelCount() == 0)
        return false;
    const auto mm = openvdb::tools::minMax(grid->tree());
    lo = double(mm.min());
    hi = double(mm.max());
    return true;
}

/// @a outline: the grid was read without its values (store::readVdbOutline), which give the
/// counts and box; the value range and the search for non-finite values need the values.
nlohmann::json describe(const openvdb::GridBase& g, const store::VdbGridOutline* outline) {
    nlohmann::json j;
    j["name"] = g.getName();
    j["type"] = g.valueType();
    j["class"] = openvdb::GridBase::gridClassToString(g.getGridClass());
    const openvdb::Vec3d vs = g.voxelSize();
    j["voxel_size"] = {vs[0], vs[1], vs[2]};
    j["uniform_voxels"] = g.hasUniformVoxels();
    j["transform"] = g.transform().mapType();
    j["active_voxels"] = outline ? outline->activeVoxels : g.activeVoxelCount();
    if (!outline)
        j["memory_bytes"] = g.memUsage();
    else if (outline->memBytes > 0)
        j["memory_bytes"] = outline->memBytes; // as the writer recorded it
    j["save_float_as_half"] = g.saveFloatAsHalf();
    const openvdb::CoordBBox ib = outline ? outline->activeBox : g.evalActiveVoxelBoundingBox();
    if (!ib.empty()) {
        j["index_bbox"] = {{ib.min().x(), ib.min().y(), ib.min().z()},
                           {ib.max().x(), ib.max().y(), ib.max().z()}};
        // World box of the active voxels' extent (voxel centres +- half a voxel).
        const openvdb::BBoxd wb = g.transform().indexToWorld(
            openvdb::BBoxd(ib.min().asVec3d() - 0.5, ib.max().asVec3d() + 0.5));
        j["world_bbox"] = {{wb.min().x(), wb.min().y(), wb.min().z()},
                           {wb.max().x(), wb.max().y(), wb.max().z()}};
    }
    if (!outline) {
        double lo = 0, hi = 0;
        if (scalarRange<openvdb::FloatGrid>(g, lo, hi) ||
            scalarRange<openvdb::DoubleGrid>(g, lo, hi) ||
            scalarRange<openvdb::Int32Grid>(g, lo, hi))
            j["value_range"] = {lo, hi};
        // The range skips NaN: say how many values are not finite, and where the first lies.
        const volume::NonFiniteReport bad = volume::findNonFinite(g);
        if (bad.count() > 0 || bad.background) {
            j["non_finite_values"] = bad.count();
            j["non_finite"] = volume::describeNonFinite(bad, g.getName());
        }
    }
    nlohmann::json meta = nlohmann::json::object();
    for (auto it = g.beginMeta(); it != g.endMeta(); ++it) {
        if (!it->second)
            continue;
        meta[it->first] = it->second->str();
    }
    j["metadata"] = meta;
    return j;
}

/// A DICOM folder or file: its series, numbered as `convert --series N` counts them.
void describeDicom(const InfoOptions& o) {
    const io::DicomSeriesList list = io::listDicomSeries(o.input);
    nlohmann::json out;
    out["path"] = o.input;
    out["ignored_files"] = list.ignoredFiles;
    out["series"] = nlohmann::json::array();
    for (const auto& s : list.series)
        out["series"].push_back({{"uid", s.uid},
                                 {"modality", s.modality},
                                 {"description", s.description},
                                 {"dims", {s.columns, s.rows, s.slices}},
                                 {"spacing", {s.spacing[0], s.spacing[1], s.spacing[2]}},
                                 {"slices", s.slices},
                                 {"first_file", s.firstFile}});
    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return;
    }
    std::printf("%s: %zu DICOM series", o.input.c_str(), list.series.size());
    if (list.ignoredFiles)
        std::printf(" (%d other file(s) ignored)", list.ignoredFiles);
    std::printf("\n");
    for (std::size_t n = 0; n < list.series.size(); ++n) {
        const auto& s = list.series[n];
        std::printf("  %zu: %s %s '%s' %dx%d, %d slices, spacing %g x %g x %g mm%s\n", n + 1,
                    s.uid.c_str(), s.modality.c_str(), s.description.c_str(), s.columns, s.rows,
                    s.slices, s.spacing[0], s.spacing[1], s.spacing[2],
                    n == 0 ? " (read by default)" : "");
    }
}

void runInfo(const InfoOptions& o) {
    if (std::filesystem::is_directory(o.input) || io::isDicomFile(o.input))
        return describeDicom(o);
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(o.input, ec);
    const bool whole = o.full || (!o.quick && (ec || bytes <= kWholeReadBytes));
    nlohmann::json out;
    out["file"] = o.input;
    out["grids"] = nlohmann::json::array();
    std::size_t count = 0;
    if (whole) {
        store::VdbCheckSummary check;
        const openvdb::GridPtrVec grids = store::readVdb(o.input, &check);
        for (const auto& g : grids)
            if (g)
                out["grids"].push_back(describe(*g, nullptr));
        count = grids.size();
        out["verified"] = check.checksummed
                              ? "every byte, and the checksum scanvdb wrote"
                              : "every byte (the file has no checksum of scanvdb's for it)";
    } else {
        const store::VdbOutline outline = store::readVdbOutline(o.input);
        for (const auto& g : outline.grids)
            out["grids"].push_back(describe(*g.grid, &g));
        count = outline.grids.size();
        // (OpenVDB's switch that turns delayed loading off makes the outline check all.)
        out["verified"] =
            outline.check.checksummed
                ? "every byte, and the checksum scanvdb wrote; voxel values not kept, so no "
                  "value range (--full reads them)"
                : "structure only: header, metadata, topology and every leaf buffer's size and "
                  "place; voxel values and the checksum not read, so no value range (--full "
                  "reads them)";
    }
    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return;
    }
    std::cout << o.input << ": " << count << " grid(s)\n";
    std::cout << "verified: " << out["verified"].get<std::string>() << "\n";
    for (const auto& g : out["grids"]) {
        std::cout << "grid '" << g["name"].get<std::string>() << "'\n";
        for (const auto& [key, value] : g.items()) {
            if (key == "name" || key == "metadata")
                continue;
            std::cout << "  " << key << ": " << value.dump() << "\n";
        }
        for (const auto& [key, value] : g["metadata"].items())
            std::cout << "  meta " << key << ": " << value.get<std::string>() << "\n";
    }
}

} // namespace

void addInfoCommand(CLI::App& app) {
    auto opt = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand("info", "Describe the grids of a .vdb file, or the series "
                                               "of a DICOM folder");
    cmd->add_option("input", opt->input, "The .vdb file, or a DICOM folder or file")->required();
    cmd->add_flag("--json", opt->json, "Print JSON instead of text");
    auto* full = cmd->add_flag("--full", opt->full,
                               "Read every voxel: check every byte and the checksum, print the "
                               "value range (the default for files up to 256 MiB)");
    cmd->add_flag("--quick", opt->quick,
                  "Read only the structure (header, metadata, topology): no value range, no "
                  "checksum (the default for larger files)")
        ->excludes(full);
    cmd->footer("Examples:\n  scanvdb info head.vdb --json\n  scanvdb info dicom_folder/");
    cmd->callback([opt] { runInfo(*opt); });
}

} // namespace scanvdb::cli
