/// @file LevelSetPathTest.cpp
/// @brief OpenVDB's level-set route against the blob's known sphere and against the direct
/// iso-surface intersector; anisotropic voxels resampled, level sets on them refused.

#include "scanvdb/render/LevelSetPath.h"
#include "scanvdb/core/Error.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;
using Ray = openvdb::math::Ray<double>;

namespace {
class LevelSetPathTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};
} // namespace

TEST_F(LevelSetPathTest, HitsTheSphereWithOutwardNormals) {
    const double sigma = 12;
    const Vec3d c(32.3, 31.7, 32.1);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(64));
    VolumeScene scene(grid);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f);
    LevelSetPath path(scene, 0.5f);
    // Negative inside (density above iso), positive outside.
    auto acc = path.levelSet().getConstAccessor();
    EXPECT_LT(acc.getValue(Coord(32, 32, 32)), 0.f);
    EXPECT_GT(acc.getValue(Coord(32, 32, 50)), 0.f);

    LevelSetPath copy(path); // per-thread copy, shares the level set
    EXPECT_EQ(&copy.levelSet(), &path.levelSet());
    IsoIntersector direct(scene, IsoSettings{});
    double worst = 0, worstAngle = 0, worstVsDirect = 0;
    int hits = 0;
    for (int i = -6; i <= 6; ++i) {
        for (int j = -6; j <= 6; ++j) {
            const Vec3d o = c + Vec3d(1.7 * i, 1.7 * j, -40);
            const Ray ray(o, Vec3d(0.05, -0.02, 1).unitSafe());
            Vec3d n;
            auto hit = copy.intersect(ray, &n);
            auto ref = direct.intersect(ray);
            ASSERT_EQ(bool(hit), bool(ref)) << i << " " << j;
            if (!hit)
                continue;
            ++hits;
            EXPECT_NEAR((ray(hit->t) - hit->world).length(), 0, 1e-6);
            const Vec3d radial = (hit->world - c).unitSafe();
            worst = std::max(worst, std::abs((hit->world - c).length() - R));
            worstAngle = std::max(worstAngle, std::acos(std::min(1.0, n.dot(radial))) * 180 / M_PI);
            // Compare t away from grazing incidence, where t magnifies radial differences.
            const double offset = (c - o).cross(ray.dir()).length();
            if (offset < 0.6 * R)
                worstVsDirect = std::max(worstVsDirect, std::abs(hit->t - ref->t));
        }
    }
    std::printf("level-set path: max | |x-c| - R | = %.3g voxel, normal %.3g deg, vs direct %.3g\n",
                worst, worstAngle, worstVsDirect);
    EXPECT_GT(hits, 100);
    // Mesh-then-rebuild loses accuracy (docs/BENCHMARKS.md measures OpenVDB's own pipeline):
    // bounds from measurement.
    EXPECT_LT(worst, 0.1);
    EXPECT_LT(worstAngle, 6.0); // measured 4.1: the level set's trilinear gradient
    EXPECT_LT(worstVsDirect, 0.1);
}

TEST_F(LevelSetPathTest, CachesPerIsoAndMissesOutsideTheData) {
    auto grid = scanvdb::analysis::makeGaussianBlob(5, Vec3d(16), Coord(33));
    VolumeScene scene(grid);
    LevelSetPath path(scene, 0.5f);
    const openvdb::FloatGrid* first = &path.levelSet();
    path.setIso(0.5f);
    EXPECT_EQ(first, &path.levelSet());
    path.setIso(2.0f); // above every value: empty, every ray misses
    EXPECT_TRUE(path.levelSet().empty());
    EXPECT_FALSE(path.intersect(Ray(Vec3d(16, 16, -10), Vec3d(0, 0, 1))));
    path.setIso(0.3f);
    auto hit = path.intersect(Ray(Vec3d(16, 16, -10), Vec3d(0, 0, 1)));
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->world.z(), 16 - scanvdb::analysis::gaussianBlobRadius(5, 0.3f), 0.1);
}

TEST_F(LevelSetPathTest, AnisotropicVoxelsAreResampledToCubes) {
    // A density on 1 x 1 x 2.5 voxels: the level set lives on cubic voxels of edge 1 (the
    // smallest) and lands where the direct trilinear surface of the same samples lies. (Both
    // sit inside the blob's true sphere: linear interpolation across 2.5-unit slices reads a
    // Gaussian low, which IsoIntersectorTest measures on its own.)
    const Vec3d voxel(1, 1, 2.5), centre(16, 16, 6.5);
    auto grid = scanvdb::analysis::makeGaussianBlob(5, centre, Coord(33, 33, 14), voxel);
    VolumeScene scene(grid);
    LevelSetPath path(scene, 0.5f);
    EXPECT_TRUE(path.levelSet().hasUniformVoxels());
    EXPECT_DOUBLE_EQ(path.levelSet().voxelSize().x(), 1.0);
    IsoSettings linear;
    linear.refineFilter = FilterKind::Linear;
    IsoIntersector direct(scene, linear);
    const Vec3d c = scanvdb::analysis::gaussianBlobCentre(centre, voxel);
    const double R = scanvdb::analysis::gaussianBlobRadius(5, 0.5f, voxel);
    for (const Vec3d dir :
         {Vec3d(0, 0, 1), Vec3d(1, 0, 0), Vec3d(0, -1, 0), Vec3d(1, 1, 1).unitSafe()}) {
        const Ray ray(c - 30.0 * dir, dir);
        auto hit = path.intersect(ray);
        auto ref = direct.intersect(ray);
        ASSERT_TRUE(hit && ref) << dir;
        EXPECT_NEAR(hit->t, ref->t, 0.25) << dir; // a tenth of the slice spacing: the mesh step
        EXPECT_NEAR((hit->world - c).length(), R, 0.3) << dir;
    }
}

TEST_F(LevelSetPathTest, RefusesALevelSetOnNonCubicVoxels) {
    auto ls = openvdb::createLevelSet<openvdb::FloatGrid>(1.0, 3.0);
    ls->setTransform(scanvdb::analysis::scaleTranslate(Vec3d(1, 1, 2.5)));
    ls->tree().setValue(Coord(0), -0.5f);
    VolumeScene scene(ls);
    EXPECT_THROW(LevelSetPath(scene, 0.f), scanvdb::ParameterError);
}

TEST_F(LevelSetPathTest, EmptyGridMisses) {
    VolumeScene scene(openvdb::FloatGrid::create(0.f));
    LevelSetPath path(scene, 0.5f);
    EXPECT_FALSE(path.intersect(Ray(Vec3d(0, 0, -10), Vec3d(0, 0, 1))));
}
