#pragma once

/// @file LevelSetBuilder.h
/// @brief The narrow-band level set `surface` that `convert --levelset ISO` writes beside the
/// density: the SDF of the same iso-surface the renderer shows, for tools (Houdini, Blender's
/// Mesh to Volume, OpenVDB's ray intersector) that want signed distances.
///
/// OpenVDB's level-set tools treat values below the iso-value as inside, while in a density
/// grid the dense side lies above it; so the density is rebuilt with its sign flipped (at
/// -ISO), which makes the inside (dense) negative, the OpenVDB and Houdini convention.
///
/// Non-uniform voxels: meshToVolume (inside levelSetRebuild) needs cubic voxels, so the level
/// set is resampled onto cubic voxels of the smallest spacing, with the density's origin and
/// orientation: nothing is refused, and the finest axis keeps its resolution.

#include <openvdb/openvdb.h>

#include <string>

namespace scanvdb::volume {

struct LevelSetOptions {
    float iso = 0.5f;
    /// Half width of the narrow band in voxels on each side (OpenVDB's and Houdini's default).
    float halfWidth = 3.f;
    std::string gridName = "surface";
};

/// The transform the level set of @a grid lives in: the grid's own when its voxels are cubic,
/// else cubic voxels of the smallest edge with the same index-origin position and rotation.
/// Throws scanvdb::Error for a non-linear (e.g. frustum) transform.
openvdb::math::Transform::Ptr levelSetTransform(const openvdb::math::Transform& densityTransform);

/// A copy of @a grid with every value (active, inactive, tiles, background) negated.
openvdb::FloatGrid::Ptr negatedCopy(const openvdb::FloatGrid& grid);

/// The narrow-band level set (class level set, world-unit distances, negative inside) of the
/// iso-surface density = options.iso. An iso-value outside the data gives an empty level set
/// (only the background). Throws scanvdb::Error naming the grid when the rebuild fails.
openvdb::FloatGrid::Ptr buildLevelSet(const openvdb::FloatGrid& density,
                                      const LevelSetOptions& options);

} // namespace scanvdb::volume
