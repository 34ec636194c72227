#pragma once

/// @file ErrorStats.h
/// @brief The error figures of the accuracy study: a surface distance that needs no closest-
/// point search, the angle between two directions, and a summary (mean, p95, max) of samples.
///
/// The distance of a point P to the iso-surface f = iso is taken as |f(P) - iso| / |grad f(P)|:
/// the first-order distance, exact for a plane and accurate to O(d^2 * curvature) elsewhere,
/// which for hits within a fraction of a voxel of the surface is far below the figures it reports.

#include <openvdb/math/Vec3.h>

#include <cstddef>
#include <vector>

namespace scanvdb::analysis {

/// |value - iso| / |gradient|; +inf when the gradient vanishes or is not finite.
double firstOrderDistance(double value, double iso, const openvdb::math::Vec3d& gradient);

/// Angle between @a a and @a b in degrees, in [0, 180]; robust near 0 and 180 (atan2 of the
/// cross and dot products, not acos of a rounded dot product). 180 when either is zero.
double angleDegrees(const openvdb::math::Vec3d& a, const openvdb::math::Vec3d& b);

/// Samples of one error figure and their summary. Non-finite samples are counted apart and
/// left out of the summary, so one degenerate point cannot hide the rest.
class ErrorStats {
public:
    void add(double value);
    void merge(const ErrorStats& other);

    std::size_t count() const { return mValues.size(); }
    std::size_t nonFinite() const { return mNonFinite; }
    double mean() const;
    /// The @a q quantile (0..1) by the nearest-rank rule; 0 for no samples.
    double quantile(double q) const;
    double p95() const { return quantile(0.95); }
    double max() const;

private:
    mutable std::vector<double> mValues;
    mutable bool mSorted = true;
    std::size_t mNonFinite = 0;
};

} // namespace scanvdb::analysis
