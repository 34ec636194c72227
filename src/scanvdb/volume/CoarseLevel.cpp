/// @file CoarseLevel.cpp
/// @brief Coarse preview levels through tools::MultiResGrid.

#include <scanvdb/volume/CoarseLevel.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/Memory.h>

#include <openvdb/tools/MultiResGrid.h>

#include <string>

namespace scanvdb::volume {

openvdb::FloatGrid::Ptr coarseLevel(openvdb::FloatGrid::Ptr grid, int level) {
    if (level < 0 || level > kMaxCoarseLevel)
        throw ParameterError("level", "must be 0.." + std::to_string(kMaxCoarseLevel) + ", not " +
                                          std::to_string(level));
    if (!grid)
        throw Error("volume", "no grid given");
    if (level == 0)
        return grid;
    const std::string name = grid->getName();
    // MultiResGrid voxelises the active tiles of its finest level: a small file of large
    // active tiles would become every one of their voxels (a float each, in leaves).
    const double tileVoxels =
        double(grid->activeVoxelCount()) - double(grid->tree().activeLeafVoxelCount());
    core::requireMemory(tileVoxels * (sizeof(float) + 1.0 / 8.0),
                        "a coarse copy of the grid's active tiles, as voxels", name);
    openvdb::tools::MultiResGrid<openvdb::FloatTree> levels(size_t(level) + 1, grid);
    openvdb::FloatGrid::Ptr coarse = levels.grid(size_t(level));
    // MultiResGrid names the level "NAME_level_N"; Blender, Houdini and `render --grid` look
    // for the grid's own name.
    coarse->setName(name);
    return coarse;
}

} // namespace scanvdb::volume
