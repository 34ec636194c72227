#pragma once

/// @file NonFinite.h
/// @brief Finds NaN and infinite values in a grid read from a file.
///
/// One NaN voxel poisons every interpolated sample and gradient that reads it (a render comes
/// out flat, with every normal replaced by the fallback), and OpenVDB's statistics skip NaN
/// silently. Values are checked on load: inactive voxels and tiles too, since filters and
/// gradients read them near the surface.

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace scanvdb::volume {

struct NonFiniteReport {
    std::uint64_t nan = 0, inf = 0; ///< values (voxels, tiles and the background)
    bool background = false;        ///< the background itself is not finite
    openvdb::Coord first;           ///< the smallest (x, y, z) of a non-finite voxel or tile
    std::uint64_t count() const { return nan + inf; }
};

/// Counts the non-finite values of a float, double, vec3s or vec3d grid (other types hold
/// none: the returned NonFiniteReport is empty).
/// @warning Runs in parallel over the leaves; the grid must not change meanwhile.
NonFiniteReport findNonFinite(const openvdb::GridBase& grid);

/// One line describing @a report for grid @a gridName, e.g. "grid 'density' holds 1 NaN ...".
std::string describeNonFinite(const NonFiniteReport& report, const std::string& gridName);

/// Throws scanvdb::Error(@a file, ...) when @a grid holds a non-finite value: what scanvdb
/// computes from it (renders, meshes) would be meaningless.
void requireFinite(const openvdb::GridBase& grid, const std::string& file);

} // namespace scanvdb::volume
