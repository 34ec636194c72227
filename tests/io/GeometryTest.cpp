/// Scanner geometry: the index-to-world affine, its LPS/RAS views and the grid transform made
/// from it, against matrices written out by hand.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/Geometry.h>
#include <scanvdb/volume/GridBuilder.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb;

namespace {

/// Direction cosines of a 30 degree turn about z, voxel 0.5 x 0.7 x 2, a gantry shear of 0.3
/// mm in y per slice: world = R * diag(s) * ijk + shear + origin, written out per axis.
io::Affine obliqueAffine() {
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    return {c * 0.5, -s * 0.7, 0.0, 10.0,  //
            s * 0.5, c * 0.7,  0.3, -20.0, //
            0.0,     0.0,      2.0, 30.0,  //
            0.0,     0.0,      0.0, 1.0};
}

} // namespace

TEST(Geometry, ApplyAffineIsMatrixTimesIndex) {
    const io::Affine m = obliqueAffine();
    const auto w = io::applyAffine(m, {2.0, 3.0, 4.0});
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    EXPECT_NEAR(w[0], 10.0 + c * 0.5 * 2 - s * 0.7 * 3, 1e-12);
    EXPECT_NEAR(w[1], -20.0 + s * 0.5 * 2 + c * 0.7 * 3 + 0.3 * 4, 1e-12);
    EXPECT_NEAR(w[2], 30.0 + 2.0 * 4, 1e-12);
    EXPECT_NEAR(io::axisSpacing(m, 0), 0.5, 1e-12);
    EXPECT_NEAR(io::axisSpacing(m, 1), 0.7, 1e-12);
    EXPECT_NEAR(io::linearDeterminant(m), 0.5 * 0.7 * 2.0, 1e-12);
}

TEST(Geometry, RasNegatesWorldXAndY) {
    const io::Affine lps = obliqueAffine();
    const io::Affine ras = io::convertFrame(lps, io::WorldFrame::RAS);
    const auto a = io::applyAffine(lps, {1.0, 5.0, 7.0});
    const auto b = io::applyAffine(ras, {1.0, 5.0, 7.0});
    EXPECT_DOUBLE_EQ(b[0], -a[0]);
    EXPECT_DOUBLE_EQ(b[1], -a[1]);
    EXPECT_DOUBLE_EQ(b[2], a[2]);
    EXPECT_EQ(io::convertFrame(lps, io::WorldFrame::LPS), lps);
    EXPECT_EQ(io::kWorldFrameNames.parse("RAS"), io::WorldFrame::RAS);
    EXPECT_THROW(io::kWorldFrameNames.parse("xyz"), ParameterError);
}

TEST(Geometry, TransformOfAnObliqueShearedMapIsThatMap) {
    const io::Affine m = obliqueAffine();
    const auto xform = volume::makeTransform(m);
    EXPECT_EQ(xform->mapType(), "AffineMap");
    for (const openvdb::Vec3d ijk :
         {openvdb::Vec3d(0, 0, 0), openvdb::Vec3d(3, -2, 5), openvdb::Vec3d(100, 7, 1)}) {
        const auto want = io::applyAffine(m, {ijk[0], ijk[1], ijk[2]});
        const openvdb::Vec3d got = xform->indexToWorld(ijk);
        for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(got[a], want[std::size_t(a)], 1e-9);
        EXPECT_TRUE(xform->worldToIndex(got).eq(ijk, 1e-9));
    }
}

TEST(Geometry, MirroredMapKeepsItsNegativeDeterminant) {
    io::Affine m = io::axisAlignedAffine({1.0, 1.0, 1.0}, {5.0, 0.0, 0.0});
    m[0] = -1.0; // i runs towards -x: radiological storage
    const auto xform = volume::makeTransform(m);
    EXPECT_TRUE(xform->indexToWorld(openvdb::Vec3d(5, 0, 0)).eq(openvdb::Vec3d(0, 0, 0), 1e-12));
    EXPECT_LT(xform->baseMap()->determinant(), 0.0);
}

TEST(Geometry, AxisAlignedMapIsTheSpacingOriginTransform) {
    const io::Affine m = io::axisAlignedAffine({0.9, 0.9, 1.5}, {-120.0, -110.0, 4.0});
    const auto a = volume::makeTransform(m);
    const auto b =
        volume::makeTransform(openvdb::Vec3d(0.9, 0.9, 1.5), openvdb::Vec3d(-120.0, -110.0, 4.0));
    EXPECT_EQ(a->mapType(), b->mapType());
    EXPECT_TRUE(*a == *b);
}

TEST(Geometry, SingularOrNonFiniteMapsAreRefused) {
    io::Affine flat = io::axisAlignedAffine({1.0, 1.0, 1.0}, {0.0, 0.0, 0.0});
    flat[10] = 0.0;
    EXPECT_THROW(volume::makeTransform(flat), ParameterError);
    io::Affine nan = io::axisAlignedAffine({1.0, 1.0, 1.0}, {0.0, 0.0, 0.0});
    nan[3] = std::nan("");
    EXPECT_THROW(volume::makeTransform(nan), ParameterError);
}
