/// The mesh of `convert --mesh` against independent truth: on a Gaussian blob the iso-surface
/// is a known world sphere, so every vertex must lie on it (to the mesher's accuracy), every
/// face must face outward, and the mesh must follow the grid's transform.

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/IsoMesh.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb;

namespace {

constexpr double kSigma = 8.0;
constexpr float kIso = 0.5f;

struct MeshError {
    double maxRadial = 0.0; ///< max | |v - c| - R | over vertices, world units
    std::size_t inwardFaces = 0;
};

MeshError meshError(const volume::IsoMesh& mesh, const openvdb::Vec3d& c, double radius) {
    MeshError e;
    for (const auto& p : mesh.points)
        e.maxRadial = std::max(e.maxRadial, std::abs((openvdb::Vec3d(p) - c).length() - radius));
    auto faceCheck = [&](const openvdb::Vec3d& a, const openvdb::Vec3d& b, const openvdb::Vec3d& d,
                         const openvdb::Vec3d& centroid) {
        if ((b - a).cross(d - a).dot(centroid - c) <= 0.0)
            ++e.inwardFaces;
    };
    for (const auto& q : mesh.quads) {
        const openvdb::Vec3d a(mesh.points[q[0]]), b(mesh.points[q[1]]), d(mesh.points[q[2]]),
            f(mesh.points[q[3]]);
        faceCheck(a, b, d, (a + b + d + f) * 0.25);
    }
    for (const auto& t : mesh.triangles) {
        const openvdb::Vec3d a(mesh.points[t[0]]), b(mesh.points[t[1]]), d(mesh.points[t[2]]);
        faceCheck(a, b, d, (a + b + d) / 3.0);
    }
    return e;
}

} // namespace

TEST(IsoMesh, BlobVerticesOnTheSphereFacesOutward) {
    const openvdb::Vec3d vs(0.8, 1.0, 1.25), origin(-7, 3, 11), ci(26.2, 21.7, 17.4);
    auto density = analysis::makeGaussianBlob(kSigma, ci, openvdb::Coord(52, 44, 36), vs, origin);
    const volume::IsoMesh mesh = volume::extractIsoMesh(*density, kIso);
    ASSERT_GT(mesh.faceCount(), 1000u);
    const MeshError e = meshError(mesh, analysis::gaussianBlobCentre(ci, vs, origin),
                                  analysis::gaussianBlobRadius(kSigma, kIso, vs));
    std::printf("adaptivity 0: %zu faces, max radial error %.4f (world; coarsest voxel 1.25)\n",
                mesh.faceCount(), e.maxRadial);
    // Dual vertices sit near the edge crossings inside their voxel: measured 0.051 world.
    EXPECT_LT(e.maxRadial, 0.1 * 1.25);
    EXPECT_EQ(e.inwardFaces, 0u) << "faces must face out of the dense region";
}

TEST(IsoMesh, AdaptivityMergesFacesAndStaysNearTheSurface) {
    const openvdb::Vec3d ci(24.3, 23.7, 24.1);
    auto density = analysis::makeGaussianBlob(kSigma, ci, openvdb::Coord(48));
    const volume::IsoMesh fine = volume::extractIsoMesh(*density, kIso, 0.0);
    const volume::IsoMesh coarse = volume::extractIsoMesh(*density, kIso, 0.5);
    EXPECT_LT(coarse.faceCount(), fine.faceCount());
    const MeshError e = meshError(coarse, analysis::gaussianBlobCentre(ci),
                                  analysis::gaussianBlobRadius(kSigma, kIso));
    std::printf("adaptivity 0.5: %zu of %zu faces, max radial error %.4f voxel\n",
                coarse.faceCount(), fine.faceCount(), e.maxRadial);
    EXPECT_LT(e.maxRadial, 0.5);
    EXPECT_EQ(e.inwardFaces, 0u);
}

TEST(IsoMesh, RefusesBadAdaptivityAndFrustums) {
    auto density = analysis::makeGaussianBlob(kSigma, openvdb::Vec3d(12), openvdb::Coord(24));
    EXPECT_THROW(volume::extractIsoMesh(*density, kIso, 1.5), Error);
    EXPECT_THROW(volume::extractIsoMesh(*density, kIso, -0.1), Error);
    density->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(24)), 0.5, 10.0, 1.0));
    EXPECT_THROW(volume::extractIsoMesh(*density, kIso), Error);
}
