#pragma once

/// @file Gradient.h
/// @brief Surface normals at hit points, from several gradient operators, so they can be
/// compared: OpenVDB's central differences of order 2/4/6 at grid points interpolated to the
/// hit, a filter's analytic gradient, a precomputed tools::gradient grid, and the course project's
/// (docs/ORIGINS.md) hand-written finite differences (section 3.1, Listings 4-6).

#include "scanvdb/render/Filter.h"
#include "scanvdb/render/VolumeScene.h"
#include <scanvdb/core/NameTable.h>

#include <openvdb/openvdb.h>

#include <memory>
#include <optional>
#include <string>

namespace scanvdb::render {

enum class GradientKind { Auto, CD2, CD4, CD6, Analytic, Precomputed, HandFD };

inline constexpr core::NameTable<GradientKind, 7> kGradientNames{
    "gradient",
    "gradient",
    {{{GradientKind::Auto, "auto"},
      {GradientKind::CD2, "cd2"},
      {GradientKind::CD4, "cd4"},
      {GradientKind::CD6, "cd6"},
      {GradientKind::Analytic, "analytic"},
      {GradientKind::Precomputed, "grid"},
      {GradientKind::HandFD, "handfd"}}}};

/// GradientKind::Auto's switch: the B-spline's analytic gradient where the gradient is at least
/// this many times the grid's noise deviation (VolumeScene::noiseSigma(); both per voxel),
/// CD2 interpolated trilinearly where it is weaker. The B-spline gradient is the most accurate
/// operator on smooth data and amplifies noise the most; CD2-linear the other way round
/// (docs/BENCHMARKS.md, normals study, has the measurements this is set from).
constexpr double kAutoGradientPerNoise = 200.0;

struct GradientSettings {
    /// Auto: chosen per hit from the noise of the data (kAutoGradientPerNoise), whatever
    /// @a filter is, except with the smoothing filter: then the analytic gradient of that
    /// filter, the normal of the surface it reconstructs. A caller picks that filter for data
    /// it wants smoothed, and there its own gradient is the best normal of the study (thin
    /// shell, noisy sphere: docs/BENCHMARKS.md, "Normals study").
    GradientKind kind = GradientKind::Auto;
    /// CD*, Precomputed, HandFD: how grid-point gradients are interpolated to the hit (Linear
    /// or CatmullRom; BSpline and Smooth read as CatmullRom). Analytic: whose analytic gradient.
    FilterKind filter = FilterKind::CatmullRom;
    /// HandFD only: store each grid-point normal in 8 bits per axis as the course project did
    /// (docs/ORIGINS.md)
    /// ((unsigned char)((-g/|g| + 1)/2*255), decoded as 2c/255 - 1).
    bool quantize8 = false;
};

/// @warning Not thread-safe (it owns accessors): one per thread.
class GradientSampler {
public:
    /// Precomputed uses the scene's cached gradient grid (built once, on first use).
    GradientSampler(const VolumeScene& scene, const GradientSettings& settings);
    GradientSampler(const GradientSampler& other);
    GradientSampler& operator=(const GradientSampler&) = delete;
    ~GradientSampler();

    /// Outward unit normal in WORLD space (-grad f / |grad f|: out of the dense side) at index
    /// position @a indexPos. Index-space gradients go to world space through the inverse
    /// transpose of the transform's Jacobian, so anisotropic voxels get correct normals
    /// (except HandFD, which by design ignores the voxel spacing as the course project did
    /// (docs/ORIGINS.md)). nullopt when the gradient is zero or non-finite; never NaN.
    /// @param block the 4^3 block of blockFilter()'s data around @a indexPos's cell (as
    ///        sampleBlock() takes it), when the caller holds it: a root search on a cubic ends
    ///        in the hit's cell (IsoIntersector::cachedCubicBlock()), and that cubic's gradient
    ///        then needs no second load. Same normal either way.
    std::optional<openvdb::Vec3d> normal(const openvdb::Vec3d& indexPos,
                                         const float* block = nullptr);

    /// The cubic whose 4^3 block normal() can use: the one whose analytic gradient it takes
    /// (the prefiltered B-spline for Auto, except with the smoothing filter).
    FilterKind blockFilter() const {
        return mSettings.kind == GradientKind::Analytic ? mSettings.filter : FilterKind::BSpline;
    }

    /// The operator Auto picks at @a indexPos (Analytic or CD2), for tests and the bench;
    /// the kind itself for the other kinds.
    GradientKind autoChoice(const openvdb::Vec3d& indexPos);

    /// Index-space gradient at grid point @a ijk for the grid-point kinds (CD*, HandFD); for
    /// HandFD it is the course project's unit vector -normal (quantised if asked), not a raw
    /// gradient.
    openvdb::Vec3d gridPointGradient(const openvdb::Coord& ijk);

private:
    /// Auto's one rule: the B-spline gradient @a g (index space) is kept where it is at
    /// least kAutoGradientPerNoise noise deviations.
    bool autoTakesBSpline(const openvdb::Vec3d& g) const { return g.length() >= mAutoThreshold; }
    /// Index-space gradient of operator @a kind interpolated by @a filter at @a p
    /// (@a block: blockFilter()'s, see normal()).
    openvdb::Vec3d indexGradient(GradientKind kind, FilterKind filter, const openvdb::Vec3d& p,
                                 const float* block = nullptr);

    const VolumeScene* mScene;
    /// The grid's map, held once (Transform::baseMap() copies a shared pointer per call).
    openvdb::math::MapBase::ConstPtr mMap;
    GradientSettings mSettings;
    FloatAccessor mAcc;
    std::unique_ptr<CoefficientAccessor> mCoeffAcc;
    std::unique_ptr<openvdb::Vec3SGrid::ConstAccessor> mGradAcc;
    /// Auto: the gradient magnitude (per voxel) below which CD2-linear is used.
    double mAutoThreshold = 0.0;
};

} // namespace scanvdb::render
