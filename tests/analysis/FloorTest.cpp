/// @file FloorTest.cpp
/// @brief Reconstruction floors and normal scores against fields whose answers are known:
/// linear fields (every filter here reproduces them exactly) and the blob sphere.

#include "scanvdb/analysis/Floor.h"
#include "scanvdb/analysis/NormalStudy.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb::analysis;
using openvdb::Vec3d;
using scanvdb::render::FilterKind;

class FloorTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

namespace {

/// f = g . (w - o) + 0.5 on a 40^3 grid of voxel size @a voxel: a plane through o. The scored
/// interior keeps 13 voxels from the grid's edge, where the B-spline prefilter (which takes the
/// background beyond the data) has decayed below float resolution (0.268^13 = 4e-8).
AnalyticScene linearScene(const Vec3d& g, const Vec3d& voxel) {
    AnalyticScene s;
    s.name = "plane";
    const Vec3d o = Vec3d(20.0) * voxel;
    s.truth.iso = 0.5;
    s.truth.value = [=](const Vec3d& w) { return g.dot(w - o) + 0.5; };
    s.truth.gradient = [=](const Vec3d&) { return g; };
    auto xform = openvdb::math::Transform::createLinearTransform(1.0);
    xform->preScale(voxel);
    s.grid = sampleField(s.truth, openvdb::Coord(40), xform);
    s.voxelUnit = std::min({voxel.x(), voxel.y(), voxel.z()});
    s.interior = openvdb::BBoxd(xform->indexToWorld(Vec3d(13)), xform->indexToWorld(Vec3d(27)));
    return s;
}

} // namespace

TEST_F(FloorTest, EveryFilterReproducesAPlane) {
    const AnalyticScene s = linearScene(Vec3d(0.03, -0.02, 0.05), Vec3d(1.0));
    scanvdb::render::VolumeScene volume(s.grid);
    const auto pts = surfacePoints(s.truth, s.interior, 100);
    ASSERT_GT(pts.size(), 50u);
    for (auto f : {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline}) {
        const FloorResult r = computeFloor(f, s, volume, pts);
        EXPECT_EQ(r.lost, 0);
        // Float samples of a field of ~1: rounding ~1e-7 over |grad| 0.06 -> ~1e-5 voxel.
        EXPECT_LT(r.distance.max(), 2e-5);
        EXPECT_LT(r.normalDegrees.max(), 1e-2);
    }
}

TEST_F(FloorTest, SphereFloorsOrderLinearAboveTheCubics) {
    const AnalyticScene s = makeGaussianSphere();
    scanvdb::render::VolumeScene volume(s.grid);
    const auto pts = surfacePoints(s.truth, s.interior, 400);
    const FloorResult lin = computeFloor(FilterKind::Linear, s, volume, pts);
    const FloorResult cr = computeFloor(FilterKind::CatmullRom, s, volume, pts);
    const FloorResult bs = computeFloor(FilterKind::BSpline, s, volume, pts);
    // Trilinear sits ~0.01 voxel off a sphere of 14 voxels (second-order error h^2 f''/8).
    EXPECT_GT(lin.distance.mean(), 2e-3);
    EXPECT_LT(lin.distance.mean(), 3e-2);
    EXPECT_LT(cr.distance.mean(), lin.distance.mean() / 5);
    EXPECT_LT(bs.distance.mean(), lin.distance.mean() / 5);
    EXPECT_EQ(lin.lost + cr.lost + bs.lost, 0);
}

TEST_F(FloorTest, NearestRootOfAPlaneIsItsFoot) {
    const AnalyticScene s = linearScene(Vec3d(0.0, 0.0, 0.04), Vec3d(1.0));
    scanvdb::render::VolumeScene volume(s.grid);
    const auto q = nearestFilterRoot(FilterKind::Linear, volume, 0.5, Vec3d(18.3, 19.1, 21.5),
                                     Vec3d(0, 0, -1), 3.0);
    ASSERT_TRUE(q);
    EXPECT_NEAR(q->z(), 20.0, 1e-4);
    EXPECT_FALSE(
        nearestFilterRoot(FilterKind::Linear, volume, 0.5, Vec3d(18, 18, 26), Vec3d(0, 0, 1), 3.0));
}

TEST_F(FloorTest, HandDifferencesIgnoreTheVoxelShapeAndEightBitsCostAFraction) {
    // World gradient along (1, 0, 1) on 1 x 1 x 2.5 voxels: the index-space difference is
    // (1, 0, 2.5), so a normal that skips the spacing leans by atan(2.5) - 45 = 23.2 degrees.
    const AnalyticScene s = linearScene(Vec3d(0.02, 0.0, 0.02), Vec3d(1, 1, 2.5));
    scanvdb::render::VolumeScene volume(s.grid);
    const auto pts = surfacePoints(s.truth, s.interior, 60);
    ASSERT_GT(pts.size(), 20u);
    const double lean = std::atan(2.5) * 180.0 / M_PI - 45.0;
    for (const NormalOperator& op : standardNormalOperators()) {
        SCOPED_TRACE(op.name);
        const NormalScore sc = scoreNormals(op, volume, s.truth, pts);
        EXPECT_EQ(sc.none, 0);
        if (op.name.rfind("handfd", 0) == 0) {
            // 8-bit storage moves each component by < 1/255: at most ~0.6 degrees more.
            EXPECT_NEAR(sc.degrees.mean(), lean, op.settings.quantize8 ? 0.6 : 1e-3);
        } else {
            EXPECT_LT(sc.degrees.max(), 1e-2);
        }
    }
}
