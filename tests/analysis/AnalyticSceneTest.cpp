/// @file AnalyticSceneTest.cpp
/// @brief The study's scenes: exact gradients against finite differences of the values, grid
/// samples against the field, surface points and true ray crossings against closed forms.

#include "scanvdb/analysis/AnalyticScene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace scanvdb::analysis;
using openvdb::Vec3d;

class AnalyticSceneTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

TEST_F(AnalyticSceneTest, GradientsMatchCentralDifferencesAndGridsHoldTheSamples) {
    for (const AnalyticScene& s : standardScenes()) {
        SCOPED_TRACE(s.name);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const auto& box = s.interior;
        for (int n = 0; n < 200; ++n) {
            const Vec3d p = box.min() + Vec3d(u(rng), u(rng), u(rng)) * box.extents();
            const double h = 1e-5 * s.voxelUnit;
            Vec3d fd;
            for (int a = 0; a < 3; ++a) {
                Vec3d e(0);
                e[a] = h;
                fd[a] = (s.truth.value(p + e) - s.truth.value(p - e)) / (2 * h);
            }
            const Vec3d g = s.truth.gradient(p);
            EXPECT_NEAR((g - fd).length(), 0.0, 1e-6 * (1.0 + g.length()) / s.voxelUnit);
        }
        if (s.name == "noisy")
            continue;
        const auto acc = s.grid->getConstAccessor();
        for (int n = 0; n < 50; ++n) {
            const auto ijk = s.grid->evalActiveVoxelBoundingBox().getStart().offsetBy(
                int(u(rng) * 20), int(u(rng) * 20), int(u(rng) * 20));
            EXPECT_FLOAT_EQ(acc.getValue(ijk),
                            float(s.truth.value(s.grid->transform().indexToWorld(ijk))));
        }
    }
}

TEST_F(AnalyticSceneTest, SurfacePointsLieOnTheSphere) {
    const AnalyticScene s = makeGaussianSphere();
    const auto pts = surfacePoints(s.truth, s.interior, 300);
    ASSERT_GT(pts.size(), 250u);
    const double R = 12.0 * std::sqrt(2.0 * std::log(2.0));
    for (const Vec3d& p : pts) {
        EXPECT_NEAR((p - Vec3d(32.3, 31.7, 32.1)).length(), R, 1e-8);
        EXPECT_TRUE(s.interior.isInside(p));
    }
    // The anisotropic sphere is the same world sphere.
    const AnalyticScene a = makeAnisotropicSphere();
    for (const Vec3d& p : surfacePoints(a.truth, a.interior, 50))
        EXPECT_NEAR((p - Vec3d(32.3, 31.7, 32.25)).length(), R, 1e-8);
}

TEST_F(AnalyticSceneTest, TrueCrossingIsTheSphereEntryOrTheStartInside) {
    const AnalyticScene s = makeGaussianSphere();
    const Vec3d c(32.3, 31.7, 32.1);
    const double R = 12.0 * std::sqrt(2.0 * std::log(2.0));
    const Vec3d d = Vec3d(0.3, -0.2, 1.0).unitSafe();
    const openvdb::math::Ray<double> ray(c - 40.0 * d + Vec3d(1.0, 2.0, 0.0).cross(d) * 0.2, d);
    // Closed-form entry: |o + t d - c| = R.
    const Vec3d oc = ray.eye() - c;
    const double b = oc.dot(d), t = -b - std::sqrt(b * b - (oc.lengthSqr() - R * R));
    bool inside = true;
    auto hit = traceTrueSurface(s.truth, ray, 0.0, 80.0, 0.05, &inside);
    ASSERT_TRUE(hit);
    EXPECT_FALSE(inside);
    EXPECT_NEAR(*hit, t, 1e-9);
    hit = traceTrueSurface(s.truth, openvdb::math::Ray<double>(c, d), 0.0, 80.0, 0.05, &inside);
    ASSERT_TRUE(hit);
    EXPECT_TRUE(inside);
    EXPECT_EQ(*hit, 0.0);
    EXPECT_FALSE(traceTrueSurface(s.truth, openvdb::math::Ray<double>(c + Vec3d(40, 0, 0), d), 0.0,
                                  80.0, 0.05));
}
