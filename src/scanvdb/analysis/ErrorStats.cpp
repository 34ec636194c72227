/// @file ErrorStats.cpp
/// @brief Surface distance, angle and error summaries.

#include "scanvdb/analysis/ErrorStats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace scanvdb::analysis {

double firstOrderDistance(double value, double iso, const openvdb::math::Vec3d& gradient) {
    const double len = gradient.length();
    if (!(len > 0.0) || !std::isfinite(len) || !std::isfinite(value)) {
        return std::numeric_limits<double>::infinity();
    }
    return std::abs(value - iso) / len;
}

double angleDegrees(const openvdb::math::Vec3d& a, const openvdb::math::Vec3d& b) {
    const double c = a.cross(b).length(), d = a.dot(b);
    if (!(a.length() > 0.0) || !(b.length() > 0.0))
        return 180.0;
    return std::atan2(c, d) * 180.0 / M_PI;
}

void ErrorStats::add(double value) {
    if (!std::isfinite(value)) {
        ++mNonFinite;
        return;
    }
    mValues.push_back(value);
    mSorted = false;
}

void ErrorStats::merge(const ErrorStats& other) {
    mValues.insert(mValues.end(), other.mValues.begin(), other.mValues.end());
    mNonFinite += other.mNonFinite;
    mSorted = false;
}

double ErrorStats::mean() const {
    if (mValues.empty())
        return 0.0;
    return std::accumulate(mValues.begin(), mValues.end(), 0.0) / double(mValues.size());
}

double ErrorStats::quantile(double q) const {
    if (mValues.empty())
        return 0.0;
    if (!mSorted) {
        std::sort(mValues.begin(), mValues.end());
        mSorted = true;
    }
    const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * double(mValues.size()));
    const std::size_t i = rank < 1.0 ? 0 : std::size_t(rank) - 1;
    return mValues[std::min(i, mValues.size() - 1)];
}

double ErrorStats::max() const {
    return mValues.empty() ? 0.0 : *std::max_element(mValues.begin(), mValues.end());
}

} // namespace scanvdb::analysis
