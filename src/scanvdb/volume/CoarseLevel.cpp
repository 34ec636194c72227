/// @file CoarseLevel.cpp
/// @brief Coarse preview levels through tools::MultiResGrid.

#include <scanvdb/volume/CoarseLevel.h>

#include <scanvdb/core/Error.h>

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
    openvdb::tools::MultiResGrid<openvdb::FloatTree> levels(size_t(level) + 1, grid);
    openvdb::FloatGrid::Ptr coarse = levels.grid(size_t(level));
    // MultiResGrid names the level "NAME_level_N"; Blender, Houdini and `render --grid` look
    // for the grid's own name.
    coarse->setName(name);
    return coarse;
}

} // namespace scanvdb::volume
