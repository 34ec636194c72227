#pragma once

/// @file NormalStudy.h
/// @brief Normal operators scored against the analytic normal, with their cost per normal.
///
/// The operators are evaluated at given world points (points on the true surface, or a
/// renderer's hits), so their error is separated from the intersection's: at a hit the angle
/// measured is what the picture shows, at a true surface point it is the operator alone.

#include "scanvdb/analysis/AnalyticScene.h"
#include "scanvdb/analysis/ErrorStats.h"
#include "scanvdb/render/Gradient.h"
#include "scanvdb/render/VolumeScene.h"

#include <string>
#include <vector>

namespace scanvdb::analysis {

/// One normal operator of the study: a render::GradientSettings and its table name.
struct NormalOperator {
    std::string name;
    render::GradientSettings settings;
};

/// The operators of the study: OpenVDB's ISGradient at grid points, cd2 interpolated
/// trilinearly ("-lin") and by Catmull-Rom ("-cr"), cd4 and cd6 by Catmull-Rom; the analytic
/// gradient of each filter; the tools::gradient grid (trilinear); and the course project's
/// hand-written differences in float and 8-bit storage (handfd, handfd8), trilinear.
std::vector<NormalOperator> standardNormalOperators();

struct NormalScore {
    ErrorStats degrees;
    /// Points where the operator gave no normal (zero or non-finite gradient).
    int none = 0;
    double secondsPerNormal = 0.0;
};

/// Scores @a op at each world point against the direction of -truth.gradient there
/// (the outward normal of the dense side). The cost is the wall time of the normal() calls
/// alone, on this thread, after one warm-up pass (so the gradient grid's one-time build and
/// cold caches are not charged to each normal).
NormalScore scoreNormals(const NormalOperator& op, const render::VolumeScene& volume,
                         const AnalyticField& truth,
                         const std::vector<openvdb::Vec3d>& worldPoints);

} // namespace scanvdb::analysis
