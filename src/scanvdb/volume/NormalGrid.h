#pragma once

/// @file NormalGrid.h
/// @brief `convert --normals`: the iso-surface normals as a Vec3 grid `normal`, the normals
/// texture of the course project (docs/ORIGINS.md) stored where every VDB tool can read it.
///
/// The normal is the outward unit normal of the density's iso-surfaces, -grad/|grad| (the
/// density grows inward), in WORLD space: tools::gradient applies the grid's transform (the
/// inverse-transpose Jacobian, so non-cubic, rotated or sheared voxels give true directions).
/// It is stored at the density's active voxels, in the density's transform; where the gradient
/// vanishes (flat regions) the normal is the zero vector. The grid's vector type is "covariant
/// normalize", which tells OpenVDB and Houdini to transform it as a normal.

#include <openvdb/openvdb.h>

#include <string>

namespace scanvdb::volume {

/// Second-order central differences (CD2) of @a density, negated and normalised, at its
/// active voxels; grid name @a name. Throws scanvdb::Error for a non-linear transform.
openvdb::Vec3SGrid::Ptr buildNormalGrid(const openvdb::FloatGrid& density,
                                        const std::string& name = "normal");

} // namespace scanvdb::volume
