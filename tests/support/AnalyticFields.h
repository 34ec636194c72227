#pragma once

/// @file AnalyticFields.h
/// @brief FloatGrids sampled from analytic fields whose iso-surfaces are known exactly, so that
/// render tests can compare hits and normals against independent truth.
///
/// Every grid is dense over the index box [0, dims-1]: all voxels in it are active and hold
/// the field sampled at the voxel centre's WORLD position; outside it reads background 0.
/// Header-only so that any test can include it without touching the test CMake.

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace scanvdb::test {

/// A linear transform: world = origin + index * voxelSize (component-wise).
inline openvdb::math::Transform::Ptr
makeScaleTranslate(const openvdb::Vec3d& voxelSize, const openvdb::Vec3d& origin = {0, 0, 0})
{
    auto xform = openvdb::math::Transform::createLinearTransform(1.0);
    xform->preScale(voxelSize);
    xform->postTranslate(origin);
    return xform;
}

/// Samples @a field (a function of the WORLD position) at every voxel centre of the index box
/// [0, dims-1] under @a xform. All those voxels are active; the background is @a background.
inline openvdb::FloatGrid::Ptr
makeGrid(const openvdb::Coord& dims, openvdb::math::Transform::Ptr xform,
         const std::function<float(const openvdb::Vec3d& world)>& field, float background = 0.f)
{
    auto grid = openvdb::FloatGrid::create(background);
    grid->setTransform(xform);
    auto acc = grid->getAccessor();
    for (int i = 0; i < dims.x(); ++i) {
        for (int j = 0; j < dims.y(); ++j) {
            for (int k = 0; k < dims.z(); ++k) {
                const openvdb::Coord ijk(i, j, k);
                acc.setValueOn(ijk, field(xform->indexToWorld(ijk)));
            }
        }
    }
    return grid;
}

/// World-space sigma of makeGaussianBlob(): @a sigmaVoxels times the smallest voxel edge.
inline double
gaussianBlobSigmaWorld(double sigmaVoxels, const openvdb::Vec3d& voxelSize = {1, 1, 1})
{
    return sigmaVoxels * std::min({voxelSize.x(), voxelSize.y(), voxelSize.z()});
}

/// WORLD radius of the iso-surface exp(-r^2 / (2 sigma^2)) = @a iso of makeGaussianBlob().
inline double
gaussianBlobRadius(double sigmaVoxels, float iso, const openvdb::Vec3d& voxelSize = {1, 1, 1})
{
    return gaussianBlobSigmaWorld(sigmaVoxels, voxelSize) * std::sqrt(-2.0 * std::log(double(iso)));
}

/// WORLD centre of makeGaussianBlob(): the world position of @a centreIndex.
inline openvdb::Vec3d
gaussianBlobCentre(const openvdb::Vec3d& centreIndex, const openvdb::Vec3d& voxelSize = {1, 1, 1},
                   const openvdb::Vec3d& origin = {0, 0, 0})
{
    return makeScaleTranslate(voxelSize, origin)->indexToWorld(centreIndex);
}

/// A Gaussian blob exp(-r^2 / (2 sigma^2)) with r the WORLD distance to the world position of
/// @a centreIndex and sigma = gaussianBlobSigmaWorld(sigmaVoxels, voxelSize); so the iso-surface
/// of value v is the world sphere of radius gaussianBlobRadius(sigmaVoxels, v, voxelSize),
/// whatever the voxel shape. Values lie in (0, 1]; dense over [0, dims-1].
inline openvdb::FloatGrid::Ptr
makeGaussianBlob(double sigmaVoxels, const openvdb::Vec3d& centreIndex, const openvdb::Coord& dims,
                 const openvdb::Vec3d& voxelSize = {1, 1, 1}, const openvdb::Vec3d& origin = {0, 0, 0})
{
    auto xform = makeScaleTranslate(voxelSize, origin);
    const openvdb::Vec3d centre = xform->indexToWorld(centreIndex);
    const double sigma = gaussianBlobSigmaWorld(sigmaVoxels, voxelSize);
    const double inv2s2 = 1.0 / (2.0 * sigma * sigma);
    return makeGrid(dims, xform, [=](const openvdb::Vec3d& w) {
        return float(std::exp(-(w - centre).lengthSqr() * inv2s2));
    });
}

/// The continuous Marschner-Lobb signal at world point @a w (see makeMarschnerLobb()).
inline double
marschnerLobb(const openvdb::Vec3d& w)
{
    constexpr double alpha = 0.25, fM = 6.0;
    const double r = std::sqrt(w.x() * w.x() + w.y() * w.y());
    const double rho = std::cos(2.0 * M_PI * fM * std::cos(M_PI * r / 2.0));
    return (1.0 - std::sin(M_PI * w.z() / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha));
}

/// The Marschner-Lobb test signal (1994) on [-1,1]^3 sampled at @a n^3 voxels (n >= 2), with
/// the usual alpha = 0.25, fM = 6; values lie in [0, 1] and iso 0.5 gives an open surface that
/// reaches the grid boundary.
inline openvdb::FloatGrid::Ptr
makeMarschnerLobb(int n)
{
    const double h = 2.0 / double(n - 1);
    auto xform = makeScaleTranslate({h, h, h}, {-1, -1, -1});
    return makeGrid(openvdb::Coord(n), xform, [](const openvdb::Vec3d& w) {
        return float(marschnerLobb(w));
    });
}

} // namespace scanvdb::test
