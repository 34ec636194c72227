#pragma once

/// @file Floor.h
/// @brief The reconstruction floor of a filter: how far the exact iso-surface of the filter's
/// reconstruction lies from the true surface, and the angle of its analytic gradient there.
///
/// No ray marching is involved: each point P on the TRUE surface is followed along the true
/// normal to the nearest root of (reconstruction - iso), found by a fine scan and bisection to
/// ~1e-12 voxel. A renderer can do no better than this with that filter (its hits lie on the
/// filter's surface at best), so a render setting's error far above its floor points at the
/// intersection or the refinement, not at the reconstruction.

#include "scanvdb/analysis/AnalyticScene.h"
#include "scanvdb/analysis/ErrorStats.h"
#include "scanvdb/render/Filter.h"
#include "scanvdb/render/VolumeScene.h"

#include <optional>
#include <vector>

namespace scanvdb::analysis {

struct FloorResult {
    render::FilterKind filter = render::FilterKind::Linear;
    /// True first-order distance of the filter's surface points, in voxels (voxelUnit).
    ErrorStats distance;
    /// Angle between the filter's analytic gradient and the true gradient there, degrees.
    ErrorStats normalDegrees;
    /// True surface points with no filter root within 3 voxels along the normal: the
    /// reconstruction has lost the surface there (thin features).
    int lost = 0;
};

/// The root of (filter - iso) nearest to world point @a p along world unit direction @a n,
/// within +-@a reach world units; the world point, or nullopt if there is none.
std::optional<openvdb::Vec3d> nearestFilterRoot(render::FilterKind filter,
                                                const render::VolumeScene& scene, double iso,
                                                const openvdb::Vec3d& p, const openvdb::Vec3d& n,
                                                double reach);

/// The floor of @a filter on @a scene (its grid wrapped in @a volume) from @a points on the
/// true surface.
FloorResult computeFloor(render::FilterKind filter, const AnalyticScene& scene,
                         const render::VolumeScene& volume,
                         const std::vector<openvdb::Vec3d>& points);

} // namespace scanvdb::analysis
