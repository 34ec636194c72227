#pragma once

/// @file Filter.h
/// @brief Reconstruction filters: the continuous field a renderer sees between voxels.
///
/// The surface a renderer finds is only as good as its reconstruction. Trilinear is cheap but
/// its iso-surface lies ~0.01 voxel from the true one on smooth fields; an interpolating
/// Catmull-Rom tricubic and a prefiltered cubic B-spline bring that floor to ~1e-4..1e-3 voxel.
/// All functions here work in index space and are pure: they read through an accessor the
/// caller owns (one per thread) and never throw.

#include <openvdb/openvdb.h>
#include <scanvdb/core/NameTable.h>

#include <string>

namespace scanvdb::render {

/// Linear: trilinear. CatmullRom: the interpolating Catmull-Rom tricubic. BSpline: the cubic
/// B-spline of prefiltered coefficients, which interpolates the voxels. Smooth: the same cubic
/// B-spline of the voxel values themselves, which does not interpolate them: a low-pass whose
/// kernel has variance 1/3 voxel^2 per axis, so it reproduces linear fields, adds 1/3 to the
/// second derivative term of each axis (x^2 reads as x^2 + 1/3), moves a surface of mean
/// curvature k (the sum of the principal curvatures, per voxel) by about k/6 voxel, and leaves
/// white noise with 0.354 of its deviation at the voxels. The surface for noisy data, where an
/// interpolating filter reproduces the noise (docs/BENCHMARKS.md, "Speed against error").
enum class FilterKind { Linear, CatmullRom, BSpline, Smooth };

inline constexpr core::NameTable<FilterKind, 4> kFilterNames{
    "filter",
    "filter",
    {{{FilterKind::Linear, "linear"},
      {FilterKind::CatmullRom, "catmullrom"},
      {FilterKind::BSpline, "bspline"},
      {FilterKind::Smooth, "smooth"}}}};

/// Index-space half width of the filter's support, in voxels beyond the cell (1 for Linear,
/// 2 for the cubics): the apron that min/max acceleration structures must include.
int filterApron(FilterKind kind);

using FloatAccessor = openvdb::FloatGrid::ConstAccessor;
class CoefficientAccessor; // render/BSplineCoefficients.h

/// Value of the reconstruction at index-space point @a p.
/// For BSpline, @a acc must read the prefiltered coefficients (render/BSplineCoefficients.h).
float sampleValue(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p);
/// The B-spline's value at @a p, from a scene's lazily built coefficients.
float sampleValue(const CoefficientAccessor& acc, const openvdb::Vec3d& p);

/// Analytic index-space gradient of the reconstruction at @a p, and its value.
openvdb::Vec3d sampleGradient(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
                              float* value = nullptr);
/// The B-spline's gradient at @a p, and its value, from a scene's lazily built coefficients.
openvdb::Vec3d sampleGradient(const CoefficientAccessor& acc, const openvdb::Vec3d& p,
                              float* value = nullptr);

/// Reads the @a n^3 voxel values of the block whose lowest corner is @a base into @a out
/// (x slowest, z fastest: out[(i*n + j)*n + k] = value at base + (i,j,k)), straight from the leaf
/// buffer when the block lies in one leaf (most blocks; ~2x faster than per-voxel lookups) and
/// otherwise piece by piece, one leaf probe per 8^3 leaf region the block overlaps.
void loadBlock(const FloatAccessor& acc, const openvdb::Coord& base, int n, float* out);
/// loadBlock() from a scene's B-spline coefficients (the same values prefilterBSpline() gives).
void loadBlock(const CoefficientAccessor& acc, const openvdb::Coord& base, int n, float* out);

/// Value of the reconstruction at fraction @a t (each in [0, 1]) of a cell, from the cell's
/// block as loadBlock() reads it: 2^3 from the cell for Linear, 4^3 from the cell - (1,1,1) for
/// the cubics. In double: sampleValue() at that point is this value rounded to float. Lets a
/// caller that samples one cell many times (a root search) load its block once, and keeps the
/// precision a root search needs where the values change by less than a float's step over
/// the tolerance (IsoIntersectorTest, TheRootIsExactWhereTheSlopeIsBelowTheValuesRounding).
double sampleBlock(FilterKind kind, const float* block, const openvdb::Vec3d& t);

/// Analytic index-space gradient of the reconstruction at fraction @a t of a cell, from the
/// cell's block as sampleBlock() takes it. Equals sampleGradient() at that point; lets the
/// normal at a hit reuse the block that the root search loaded last.
openvdb::Vec3d sampleBlockGradient(FilterKind kind, const float* block, const openvdb::Vec3d& t);

} // namespace scanvdb::render
