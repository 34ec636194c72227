#pragma once

/// @file AnalyticScene.h
/// @brief The scenes of the accuracy study: analytic fields with exact values and gradients,
/// sampled on grids, so that every hit and normal can be scored against independent truth.
///
/// A scene pairs the TRUE field (what the samples were taken from) with the grid a renderer
/// sees. For the noisy sphere the grid holds the samples plus noise while the truth stays the
/// clean field: the error then shows how far noise pushes the surface, not how well a filter
/// reproduces the noise.

#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::analysis {

/// A scalar field in WORLD coordinates with its exact gradient and the iso-value whose
/// surface is studied.
struct AnalyticField {
    std::function<double(const openvdb::Vec3d&)> value;
    std::function<openvdb::Vec3d(const openvdb::Vec3d&)> gradient;
    double iso = 0.5;
};

struct AnalyticScene {
    std::string name;
    /// One line for tables: the field, its size in voxels and what makes it hard.
    std::string description;
    AnalyticField truth;
    /// The sampled grid: dense and active over its index box, background 0.
    openvdb::FloatGrid::Ptr grid;
    /// World length of one error unit: the smallest voxel edge, so errors read "in voxels".
    double voxelUnit = 1.0;
    /// World box in which the truth is scored: the grid's voxel cells shrunk by 3 voxels
    /// (keeps floor points away from where the cubic filters read the background).
    openvdb::BBoxd interior;
};

/// Gaussian blob exp(-r^2 / 2 sigma^2), sigma 12 voxels, iso 0.5 (a sphere of radius 14.1
/// voxels), on 64^3 voxels; the centre is off the grid points so no symmetry hides errors.
AnalyticScene makeGaussianSphere();
/// The same blob on 1 x 1 x 2.5 voxels (CT-like slices), sigma 12 world units.
AnalyticScene makeAnisotropicSphere();
/// The blob plus Gaussian noise of standard deviation @a sigmaNoise (fixed @a seed).
AnalyticScene makeNoisySphere(double sigmaNoise = 0.005, unsigned seed = 7);
/// exp(-d^2 / 2 s^2), d the distance to a circle of radius 22 voxels, s = 5: at iso 0.5 a
/// torus of tube radius 5.9 voxels; saddle-shaped curvature on its inner side.
AnalyticScene makeTorus();
/// Marschner-Lobb (f_M = 6, alpha = 0.25) on [-1,1]^3 at @a n^3 samples, iso 0.5: an open
/// surface with ripples of about 3.4 samples per wavelength at n = 41.
AnalyticScene makeMarschnerLobb(int n = 41);
/// A spherical shell exp(-(r - 14)^2 / 2 s^2), s = 0.5 voxel, iso 0.5: a sheet 1.18 voxels
/// thick, below what voxel samples resolve (the true surface seen from outside is its outer
/// sphere).
AnalyticScene makeThinShell();

/// All analytic scenes of the study, in table order.
std::vector<AnalyticScene> standardScenes();

/// world = origin + index * voxel (component-wise): the transform of every scene grid.
openvdb::math::Transform::Ptr scaleTranslate(const openvdb::Vec3d& voxel,
                                             const openvdb::Vec3d& origin = {0, 0, 0});

/// exp(-|w - centre|^2 / 2 sigma^2) of the world point w, with its exact gradient; its
/// iso-surface of value v is the world sphere of radius sigma * sqrt(-2 ln v).
AnalyticField gaussianBlob(const openvdb::Vec3d& centre, double sigma, double iso);

/// The Marschner-Lobb signal (f_M = 6, alpha = 0.25) on world [-1,1]^3, values in [0, 1],
/// with its exact gradient, at iso 0.5.
AnalyticField marschnerLobb();

/// Samples @a value (a function of the WORLD position) at the voxel centres of the index box
/// [0, dims-1] under @a xform: all those voxels active, the rest @a background.
openvdb::FloatGrid::Ptr sampleField(const std::function<double(const openvdb::Vec3d&)>& value,
                                    const openvdb::Coord& dims, openvdb::math::Transform::Ptr xform,
                                    float background = 0.f);
/// The same for an analytic field's value.
openvdb::FloatGrid::Ptr sampleField(const AnalyticField& field, const openvdb::Coord& dims,
                                    openvdb::math::Transform::Ptr xform);

/// A Gaussian blob on voxels of any shape, the fixture of the render and volume tests: sigma
/// is @a sigmaVoxels times the smallest voxel edge, so the iso-surface of value v is the
/// world sphere of radius gaussianBlobRadius() about gaussianBlobCentre(), whatever the voxel
/// shape. Values lie in (0, 1]; the grid is dense over [0, dims-1], background 0.
openvdb::FloatGrid::Ptr makeGaussianBlob(double sigmaVoxels, const openvdb::Vec3d& centreIndex,
                                         const openvdb::Coord& dims,
                                         const openvdb::Vec3d& voxelSize = {1, 1, 1},
                                         const openvdb::Vec3d& origin = {0, 0, 0});
double gaussianBlobSigmaWorld(double sigmaVoxels, const openvdb::Vec3d& voxelSize = {1, 1, 1});
double gaussianBlobRadius(double sigmaVoxels, float iso,
                          const openvdb::Vec3d& voxelSize = {1, 1, 1});
openvdb::Vec3d gaussianBlobCentre(const openvdb::Vec3d& centreIndex,
                                  const openvdb::Vec3d& voxelSize = {1, 1, 1},
                                  const openvdb::Vec3d& origin = {0, 0, 0});

/// Points on the true surface: random points of @a box moved onto f = iso by Newton steps
/// along the gradient; points that do not converge to 1e-10 world units or leave the box are
/// dropped. Deterministic for a given @a seed.
std::vector<openvdb::Vec3d> surfacePoints(const AnalyticField& field, const openvdb::BBoxd& box,
                                          int count, unsigned seed = 1);

/// The true first crossing of a world ray with f = iso inside [t0, t1]: f sampled every
/// @a step world units, the bracket bisected to 1e-12 relative. Sets @a startedInside when f
/// is already >= iso at t0 (the hit is then t0).
std::optional<double> traceTrueSurface(const AnalyticField& field,
                                       const openvdb::math::Ray<double>& ray, double t0, double t1,
                                       double step, bool* startedInside = nullptr);

} // namespace scanvdb::analysis
