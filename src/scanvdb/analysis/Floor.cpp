/// @file Floor.cpp
/// @brief Filter iso-surface points nearest the true surface, and their errors.

#include "scanvdb/analysis/Floor.h"

#include <scanvdb/render/BSplineCoefficients.h>

#include <cmath>
#include <optional>

namespace scanvdb::analysis {

using openvdb::Vec3d;

namespace {

/// The reconstruction of @a filter over @a scene's grid: value and index-space gradient at an
/// index-space point, read from the grid, or from the B-spline coefficients for BSpline.
class FilterField {
public:
    /// The scene's coefficients are looked at (and their index made) for BSpline only.
    FilterField(render::FilterKind filter, const render::VolumeScene& scene)
        : mFilter(filter), mAcc(scene.grid().getConstAccessor()) {
        if (filter == render::FilterKind::BSpline)
            mCoeff.emplace(scene.bsplineCoefficients());
    }
    double value(const Vec3d& q) const {
        return mCoeff ? render::sampleValue(*mCoeff, q) : render::sampleValue(mFilter, mAcc, q);
    }
    Vec3d gradient(const Vec3d& q) const {
        return mCoeff ? render::sampleGradient(*mCoeff, q)
                      : render::sampleGradient(mFilter, mAcc, q);
    }

private:
    render::FilterKind mFilter;
    render::FloatAccessor mAcc;
    std::optional<render::CoefficientAccessor> mCoeff;
};

} // namespace

std::optional<Vec3d> nearestFilterRoot(render::FilterKind filter, const render::VolumeScene& scene,
                                       double iso, const Vec3d& p, const Vec3d& n, double reach) {
    const FilterField field(filter, scene);
    const auto& xform = scene.grid().transform();
    auto h = [&](double s) { return field.value(xform.worldToIndex(p + s * n)) - iso; };
    const double h0 = h(0.0);
    if (h0 == 0.0)
        return p;
    // Scan outward in both directions in steps of 1/120 of the reach; the nearest sign change
    // wins.
    const int steps = 120;
    const double ds = reach / steps;
    double prevPos = h0, prevNeg = h0;
    for (int k = 1; k <= steps; ++k) {
        for (int side : {1, -1}) {
            const double s = side * k * ds;
            const double v = h(s);
            double& prev = side > 0 ? prevPos : prevNeg;
            if ((prev < 0.0) != (v < 0.0)) {
                double a = s - side * ds, b = s, fa = prev;
                for (int i = 0; i < 80; ++i) {
                    const double m = 0.5 * (a + b), fm = h(m);
                    if ((fm < 0.0) == (fa < 0.0)) {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                    }
                }
                return p + 0.5 * (a + b) * n;
            }
            prev = v;
        }
    }
    return std::nullopt;
}

FloorResult computeFloor(render::FilterKind filter, const AnalyticScene& scene,
                         const render::VolumeScene& volume, const std::vector<Vec3d>& points) {
    FloorResult r;
    r.filter = filter;
    const FilterField field(filter, volume);
    const auto& xform = volume.grid().transform();
    for (const Vec3d& p : points) {
        const Vec3d n = scene.truth.gradient(p).unitSafe();
        const auto q =
            nearestFilterRoot(filter, volume, scene.truth.iso, p, n, 3.0 * scene.voxelUnit);
        if (!q) {
            ++r.lost;
            continue;
        }
        const Vec3d gTrue = scene.truth.gradient(*q);
        r.distance.add(firstOrderDistance(scene.truth.value(*q), scene.truth.iso, gTrue) /
                       scene.voxelUnit);
        const Vec3d qi = xform.worldToIndex(*q);
        const Vec3d gFilter = xform.baseMap()->applyIJT(field.gradient(qi), qi);
        r.normalDegrees.add(angleDegrees(gFilter, gTrue));
    }
    return r;
}

} // namespace scanvdb::analysis
