#pragma once

/// @file CoarseLevel.h
/// @brief A coarse copy of a grid for previews: one level of OpenVDB's tools::MultiResGrid.

#include <openvdb/openvdb.h>

namespace scanvdb::volume {

/// The coarsest level coarseLevel() builds: voxels 16 times as large per axis.
constexpr int kMaxCoarseLevel = 4;

/// Level @a level of a tools::MultiResGrid built from @a grid: every level halves the
/// resolution per axis, each coarse voxel the full-weighting average of the 3^3 fine voxels
/// around its centre, so a preview has an eighth of the voxels per level and the surfaces of
/// the data smoothed at its scale. The coarse grid keeps the grid's name, class and metadata;
/// its transform is 2^level times as large in index space (coarse voxel i sits where fine
/// voxel 2i does), so it renders in the same place. Level 0 returns @a grid itself.
///
/// MultiResGrid works on the fine tree in place: @a grid's tree is taken and the grid left
/// empty (pass a deep copy to keep it), so the peak memory is the fine tree and the levels.
/// Throws scanvdb::ParameterError("level", ...) outside 0..kMaxCoarseLevel.
openvdb::FloatGrid::Ptr coarseLevel(openvdb::FloatGrid::Ptr grid, int level);

} // namespace scanvdb::volume
