/// @file ErrorStatsTest.cpp
/// @brief Error summaries, angles and the first-order surface distance against hand values.

#include "scanvdb/analysis/ErrorStats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace scanvdb::analysis;
using openvdb::math::Vec3d;

TEST(ErrorStatsTest, MeanQuantileMaxAndNonFiniteApart) {
    ErrorStats s;
    for (int i = 1; i <= 100; ++i)
        s.add(double(i));
    s.add(std::numeric_limits<double>::quiet_NaN());
    s.add(std::numeric_limits<double>::infinity());
    EXPECT_EQ(s.count(), 100u);
    EXPECT_EQ(s.nonFinite(), 2u);
    EXPECT_DOUBLE_EQ(s.mean(), 50.5);
    EXPECT_DOUBLE_EQ(s.p95(), 95.0);
    EXPECT_DOUBLE_EQ(s.quantile(0.0), 1.0);
    EXPECT_DOUBLE_EQ(s.max(), 100.0);
    ErrorStats t;
    t.add(1000.0);
    s.merge(t);
    EXPECT_DOUBLE_EQ(s.max(), 1000.0);
    EXPECT_EQ(ErrorStats().mean(), 0.0);
}

TEST(ErrorStatsTest, AngleIsAccurateNearZeroAndOneEighty) {
    const double eps = 1e-9;
    EXPECT_NEAR(angleDegrees(Vec3d(1, 0, 0), Vec3d(1, eps, 0)), eps * 180.0 / M_PI, 1e-15);
    EXPECT_NEAR(angleDegrees(Vec3d(1, 0, 0), Vec3d(-1, eps, 0)), 180.0 - eps * 180.0 / M_PI, 1e-9);
    EXPECT_NEAR(angleDegrees(Vec3d(2, 0, 0), Vec3d(0, 0, 5)), 90.0, 1e-12);
    EXPECT_EQ(angleDegrees(Vec3d(0), Vec3d(1, 0, 0)), 180.0);
}

TEST(ErrorStatsTest, FirstOrderDistanceIsExactForALinearField) {
    // f = 3x + 4y: |grad| = 5, so (f - iso) / 5 is the Euclidean distance to the plane.
    const Vec3d g(3, 4, 0), p(1.0, 2.0, 7.0);
    const double iso = 1.0, f = g.dot(p);
    const Vec3d foot = p - (f - iso) / g.lengthSqr() * g;
    EXPECT_NEAR(firstOrderDistance(f, iso, g), (p - foot).length(), 1e-12);
    EXPECT_TRUE(std::isinf(firstOrderDistance(f, iso, Vec3d(0))));
}
