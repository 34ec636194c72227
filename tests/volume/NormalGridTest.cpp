/// The `normal` grid of `convert --normals` against independent truth: on a Gaussian blob the
/// outward normal at world point p is (p - c)/|p - c| exactly, whatever the voxel shape or the
/// transform's rotation; the grid must match it within a stated angle at the voxels near the
/// iso-surfaces and hold unit vectors of vector type "covariant normalize".

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/NormalGrid.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb;

namespace {

constexpr double kSigma = 8.0;

/// Max angle (degrees) between the grid's normals and the analytic ones, over active voxels
/// between 0.5 and 2 sigma from the centre (where the iso-surfaces of interest lie).
double maxAngleDeg(const openvdb::Vec3SGrid& normals, const openvdb::Vec3d& centre, double sigma,
                   std::size_t* tested) {
    double worst = 0.0;
    *tested = 0;
    for (auto it = normals.cbeginValueOn(); it; ++it) {
        const openvdb::Vec3d p = normals.indexToWorld(it.getCoord());
        const double r = (p - centre).length();
        if (r < 0.5 * sigma || r > 2.0 * sigma)
            continue;
        const openvdb::Vec3d truth = (p - centre) / r;
        const openvdb::Vec3d n(*it);
        EXPECT_NEAR(n.length(), 1.0, 1e-5);
        worst = std::max(worst, std::acos(std::clamp(n.dot(truth) / n.length(), -1.0, 1.0)));
        ++*tested;
    }
    return worst * 180.0 / M_PI;
}

} // namespace

TEST(NormalGrid, BlobOnAnisotropicRotatedVoxels) {
    const openvdb::Vec3d vs(0.8, 1.0, 1.25), origin(-7, 3, 11), ci(26.2, 21.7, 17.4);
    auto density = analysis::makeGaussianBlob(kSigma, ci, openvdb::Coord(52, 44, 36), vs, origin);
    const double sigma = analysis::gaussianBlobSigmaWorld(kSigma, vs);
    auto normals = volume::buildNormalGrid(*density);
    EXPECT_EQ(normals->getName(), "normal");
    EXPECT_EQ(normals->getVectorType(), openvdb::VEC_COVARIANT_NORMALIZE);
    EXPECT_EQ(normals->activeVoxelCount(), density->activeVoxelCount());
    std::size_t tested = 0;
    const double angle =
        maxAngleDeg(*normals, analysis::gaussianBlobCentre(ci, vs, origin), sigma, &tested);
    std::printf("anisotropic: max angle %.4f deg over %zu voxels\n", angle, tested);
    ASSERT_GT(tested, 5000u);
    // CD2 on a sigma-8-voxel Gaussian errs by O((h/sigma)^2) per axis: measured 0.34 deg.
    EXPECT_LT(angle, 1.0);

    // Turn the world (convert --up y): the normals turn with it, in world space.
    openvdb::math::Transform::Ptr xform = density->transform().copy();
    xform->postRotate(-M_PI / 2.0, openvdb::math::X_AXIS);
    density->setTransform(xform);
    auto turned = volume::buildNormalGrid(*density);
    const double turnedAngle = maxAngleDeg(*turned, density->indexToWorld(ci), sigma, &tested);
    std::printf("rotated: max angle %.4f deg over %zu voxels\n", turnedAngle, tested);
    EXPECT_LT(turnedAngle, 1.0);
}

TEST(NormalGrid, FlatRegionsGiveZeroVectors) {
    openvdb::FloatGrid grid(0.f);
    grid.tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), 0.5f, true);
    auto normals = volume::buildNormalGrid(grid);
    EXPECT_EQ(normals->tree().getValue(openvdb::Coord(8)), openvdb::Vec3s(0.f));
    // At the box face the density drops outward: the normal points out (-x at x = 0).
    const openvdb::Vec3s n = normals->tree().getValue(openvdb::Coord(0, 8, 8));
    EXPECT_NEAR(n.x(), -1.f, 1e-6);
}

TEST(NormalGrid, RefusesAFrustum) {
    auto density = analysis::makeGaussianBlob(kSigma, openvdb::Vec3d(12), openvdb::Coord(24));
    density->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(24)), 0.5, 10.0, 1.0));
    EXPECT_THROW(volume::buildNormalGrid(*density), Error);
}
