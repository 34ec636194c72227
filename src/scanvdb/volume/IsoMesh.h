#pragma once

/// @file IsoMesh.h
/// @brief The iso-surface of a density grid as a polygon mesh in world coordinates, for
/// `convert --mesh` (tools::volumeToMesh).
///
/// Winding: OpenVDB's mesher orients polygons toward larger values; for a density (dense
/// inside) that points inward, so the faces are reversed: every face's counter-clockwise
/// normal points out of the dense region, the way Blender and Houdini shade and the way a
/// mesh of a level set comes out.

#include <openvdb/openvdb.h>

#include <vector>

namespace scanvdb::volume {

struct IsoMesh {
    std::vector<openvdb::Vec3s> points; ///< world coordinates
    /// Faces as point indices, counter-clockwise seen from outside.
    std::vector<openvdb::Vec4I> quads;
    std::vector<openvdb::Vec3I> triangles;
    std::size_t faceCount() const { return quads.size() + triangles.size(); }
};

/// Meshes density = @a iso. @a adaptivity in [0, 1]: 0 keeps every voxel's quad, larger
/// values merge flat regions into fewer polygons. Throws scanvdb::Error for a non-linear
/// transform or an adaptivity outside [0, 1].
IsoMesh extractIsoMesh(const openvdb::FloatGrid& density, float iso, double adaptivity = 0.0);

} // namespace scanvdb::volume
