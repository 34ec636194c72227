/// @file InfoCommand.cpp
/// @brief `scanvdb info`: what a .vdb file holds, as text or JSON.

#include "Commands.h"

#include <scanvdb/volume/NonFinite.h>
#include <scanvdb/volume/VdbFile.h>

#include <openvdb/tools/Statistics.h>

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace scanvdb::cli {

namespace {

struct InfoOptions {
    std::string input;
    bool json = false;
};

/// Value range of scalar grids (active values and tiles), null for other types.
template <typename GridT>
bool scalarRange(const openvdb::GridBase& base, double& lo, double& hi)
{
    const auto* grid = dynamic_cast<const GridT*>(&base);
    if (!grid) return false;
    if (grid->tree().activeVoxelCount() == 0) return false;
    const auto mm = openvdb::tools::minMax(grid->tree());
    lo = double(mm.min());
    hi = double(mm.max());
    return true;
}

nlohmann::json describe(const openvdb::GridBase& g)
{
    nlohmann::json j;
    j["name"] = g.getName();
    j["type"] = g.valueType();
    j["class"] = openvdb::GridBase::gridClassToString(g.getGridClass());
    const openvdb::Vec3d vs = g.voxelSize();
    j["voxel_size"] = {vs[0], vs[1], vs[2]};
    j["uniform_voxels"] = g.hasUniformVoxels();
    j["transform"] = g.transform().mapType();
    j["active_voxels"] = g.activeVoxelCount();
    j["memory_bytes"] = g.memUsage();
    j["save_float_as_half"] = g.saveFloatAsHalf();
    const openvdb::CoordBBox ib = g.evalActiveVoxelBoundingBox();
    if (!ib.empty()) {
        j["index_bbox"] = {{ib.min().x(), ib.min().y(), ib.min().z()},
                           {ib.max().x(), ib.max().y(), ib.max().z()}};
        // World box of the active voxels' extent (voxel centres +- half a voxel).
        const openvdb::BBoxd wb = g.transform().indexToWorld(
            openvdb::BBoxd(ib.min().asVec3d() - 0.5, ib.max().asVec3d() + 0.5));
        j["world_bbox"] = {{wb.min().x(), wb.min().y(), wb.min().z()},
                           {wb.max().x(), wb.max().y(), wb.max().z()}};
    }
    double lo = 0, hi = 0;
    if (scalarRange<openvdb::FloatGrid>(g, lo, hi) || scalarRange<openvdb::DoubleGrid>(g, lo, hi) ||
        scalarRange<openvdb::Int32Grid>(g, lo, hi))
        j["value_range"] = {lo, hi};
    // The range skips NaN: say how many values are not finite, and where the first lies.
    const volume::NonFiniteReport bad = volume::findNonFinite(g);
    if (bad.count() > 0 || bad.background) {
        j["non_finite_values"] = bad.count();
        j["non_finite"] = volume::describeNonFinite(bad, g.getName());
    }
    nlohmann::json meta = nlohmann::json::object();
    for (auto it = g.beginMeta(); it != g.endMeta(); ++it) {
        if (!it->second) continue;
        meta[it->first] = it->second->str();
    }
    j["metadata"] = meta;
    return j;
}

void runInfo(const InfoOptions& o)
{
    const openvdb::GridPtrVec grids = volume::readVdb(o.input);
    nlohmann::json out;
    out["file"] = o.input;
    out["grids"] = nlohmann::json::array();
    for (const auto& g : grids)
        if (g) out["grids"].push_back(describe(*g));
    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return;
    }
    std::cout << o.input << ": " << grids.size() << " grid(s)\n";
    for (const auto& g : out["grids"]) {
        std::cout << "grid '" << g["name"].get<std::string>() << "'\n";
        for (const auto& [key, value] : g.items()) {
            if (key == "name" || key == "metadata") continue;
            std::cout << "  " << key << ": " << value.dump() << "\n";
        }
        for (const auto& [key, value] : g["metadata"].items())
            std::cout << "  meta " << key << ": " << value.get<std::string>() << "\n";
    }
}

} // namespace

void addInfoCommand(CLI::App& app)
{
    auto opt = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand("info", "Describe the grids of a .vdb file");
    cmd->add_option("input", opt->input, "The .vdb file")->required();
    cmd->add_flag("--json", opt->json, "Print JSON instead of text");
    cmd->footer("Example:\n  scanvdb info head.vdb --json");
    cmd->callback([opt] { runInfo(*opt); });
}

} // namespace scanvdb::cli
