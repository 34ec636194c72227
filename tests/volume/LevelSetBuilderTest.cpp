/// The level set `surface` of `convert --levelset` against independent truth: the iso-surface
/// density = iso of a Gaussian blob is a known world sphere, so the level set must be zero on
/// it, negative inside and positive outside with world-unit distances, also on non-cubic
/// voxels (resampled to cubic ones) and under a rotated transform (`--up y`).

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/LevelSetBuilder.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <openvdb/tools/Interpolation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace scanvdb;

namespace {

constexpr double kSigma = 8.0; // voxels: smooth enough that trilinear meshing is ~0.05 voxel off
constexpr float kIso = 0.5f;

struct SphereError {
    double maxOnSurface = 0.0; ///< max |phi| on the true sphere, world units
    double maxDistance = 0.0;  ///< max |phi - signed distance| at +-1 voxel, world units
    bool signsRight = true;
};

/// Samples @a ls at random points of the world sphere (centre, radius) and one voxel in and out
/// (further out, trilinear samples would read voxels beyond the 3-voxel band, clamped).
SphereError sphereError(const openvdb::FloatGrid& ls, const openvdb::Vec3d& centre, double radius) {
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(ls);
    std::mt19937 rng(7);
    std::normal_distribution<double> n;
    const double h = ls.voxelSize()[0];
    SphereError e;
    for (int s = 0; s < 500; ++s) {
        openvdb::Vec3d d(n(rng), n(rng), n(rng));
        d.normalize();
        e.maxOnSurface =
            std::max(e.maxOnSurface, std::abs(double(sampler.wsSample(centre + d * radius))));
        const double in = sampler.wsSample(centre + d * (radius - h));
        const double out = sampler.wsSample(centre + d * (radius + h));
        e.signsRight = e.signsRight && in < 0 && out > 0;
        e.maxDistance = std::max({e.maxDistance, std::abs(in + h), std::abs(out - h)});
    }
    return e;
}

} // namespace

TEST(LevelSetBuilder, BlobSphereOnCubicVoxels) {
    const openvdb::Vec3d centreIndex(24.3, 23.7, 24.1);
    auto density = analysis::makeGaussianBlob(kSigma, centreIndex, openvdb::Coord(48));
    volume::LevelSetOptions opt;
    opt.iso = kIso;
    auto ls = volume::buildLevelSet(*density, opt);
    EXPECT_EQ(ls->getName(), "surface");
    EXPECT_EQ(ls->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_TRUE(ls->hasUniformVoxels());
    EXPECT_NEAR(ls->background(), 3.0, 1e-6); // half width 3 voxels of size 1
    const double radius = analysis::gaussianBlobRadius(kSigma, kIso);
    const SphereError e = sphereError(*ls, analysis::gaussianBlobCentre(centreIndex), radius);
    // The mesher's dual vertices and the trilinear reading of distances put the zero crossing
    // ~0.1 voxel off the sphere at worst (measured 0.115); an axis, sign or unit error is
    // several voxels.
    EXPECT_LT(e.maxOnSurface, 0.15) << "zero crossing off the iso-surface";
    EXPECT_LT(e.maxDistance, 0.2) << "not a world-unit distance";
    EXPECT_TRUE(e.signsRight) << "inside (density > iso) must be negative";
    std::printf("cubic: max |phi| on sphere %.4f, max distance error %.4f voxel\n", e.maxOnSurface,
                e.maxDistance);
}

TEST(LevelSetBuilder, NonCubicVoxelsAreResampledToTheSmallestEdge) {
    const openvdb::Vec3d vs(0.8, 1.0, 1.5), origin(-10, 5, 2), centreIndex(23.2, 19.6, 14.3);
    auto density =
        analysis::makeGaussianBlob(kSigma, centreIndex, openvdb::Coord(48, 40, 30), vs, origin);
    ASSERT_FALSE(density->hasUniformVoxels());
    auto ls = volume::buildLevelSet(*density, {kIso, 3.f, "surface"});
    ASSERT_TRUE(ls->hasUniformVoxels());
    EXPECT_NEAR(ls->voxelSize()[0], 0.8, 1e-12);
    // Same world position of index (0,0,0): the density's origin.
    EXPECT_NEAR((ls->indexToWorld(openvdb::Vec3d(0)) - origin).length(), 0.0, 1e-9);
    const double radius = analysis::gaussianBlobRadius(kSigma, kIso, vs);
    const SphereError e =
        sphereError(*ls, analysis::gaussianBlobCentre(centreIndex, vs, origin), radius);
    // The coarse z (1.5) sets the meshing error: the cubic bound times the coarse edge.
    EXPECT_LT(e.maxOnSurface, 0.15 * 1.5);
    EXPECT_LT(e.maxDistance, 0.2 * 1.5);
    EXPECT_TRUE(e.signsRight);
    std::printf("non-cubic: max |phi| on sphere %.4f, max distance error %.4f (world)\n",
                e.maxOnSurface, e.maxDistance);
}

TEST(LevelSetBuilder, RotatedTransformKeepsTheWorldSphere) {
    const openvdb::Vec3d centreIndex(24.3, 23.7, 24.1);
    auto density = analysis::makeGaussianBlob(kSigma, centreIndex, openvdb::Coord(48));
    const openvdb::Vec3d centre = density->indexToWorld(centreIndex);
    openvdb::math::Transform::Ptr xform = density->transform().copy();
    xform->postRotate(-M_PI / 2.0, openvdb::math::X_AXIS); // what convert --up y does
    density->setTransform(xform);
    const openvdb::Vec3d rotated = density->indexToWorld(centreIndex);
    // (x, y, z) -> (x, z, -y)
    EXPECT_NEAR((rotated - openvdb::Vec3d(centre.x(), centre.z(), -centre.y())).length(), 0.0,
                1e-9);
    auto ls = volume::buildLevelSet(*density, {kIso, 3.f, "surface"});
    const SphereError e = sphereError(*ls, rotated, analysis::gaussianBlobRadius(kSigma, kIso));
    EXPECT_LT(e.maxOnSurface, 0.15);
    EXPECT_TRUE(e.signsRight);
}

TEST(LevelSetBuilder, IsoOutsideTheDataGivesAnEmptyLevelSet) {
    auto density = analysis::makeGaussianBlob(kSigma, openvdb::Vec3d(12), openvdb::Coord(24));
    auto ls = volume::buildLevelSet(*density, {2.f, 3.f, "surface"});
    EXPECT_EQ(ls->activeVoxelCount(), 0u);
    EXPECT_EQ(ls->getGridClass(), openvdb::GRID_LEVEL_SET);
}

TEST(LevelSetBuilder, NegatedCopyFlipsInactiveValuesToo) {
    openvdb::FloatGrid grid(0.f);
    grid.tree().setValueOff(openvdb::Coord(1, 2, 3), 0.75f); // an "inside" value the builder drops
    grid.tree().setValueOn(openvdb::Coord(1, 2, 4), 0.25f);
    grid.tree().addTile(2, openvdb::Coord(4096), 0.5f, false);
    auto neg = volume::negatedCopy(grid);
    EXPECT_EQ(neg->tree().getValue(openvdb::Coord(1, 2, 3)), -0.75f);
    EXPECT_FALSE(neg->tree().isValueOn(openvdb::Coord(1, 2, 3)));
    EXPECT_EQ(neg->tree().getValue(openvdb::Coord(1, 2, 4)), -0.25f);
    EXPECT_EQ(neg->tree().getValue(openvdb::Coord(4096)), -0.5f);
}

TEST(LevelSetBuilder, RefusesAFrustum) {
    auto density = analysis::makeGaussianBlob(kSigma, openvdb::Vec3d(12), openvdb::Coord(24));
    density->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(24)), 0.5, 10.0, 1.0));
    EXPECT_THROW(volume::buildLevelSet(*density, {kIso, 3.f, "surface"}), Error);
}
