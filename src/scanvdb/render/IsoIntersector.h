#pragma once

/// @file IsoIntersector.h
/// @brief First crossing of an iso-surface along a ray: a march that skips space which cannot
/// hold the iso-value, then a refinement onto the surface of a chosen reconstruction filter.
///
/// The default (march trilinear samples over leaves whose value range holds the iso-value,
/// refine onto the Catmull-Rom surface) gives hits at the cubic accuracy floor for close to the
/// cost of trilinear marching. Exact refinement with the Linear filter instead walks every cell
/// of the candidate leaves and solves the cubic that the trilinear interpolant is along a ray
/// (Parker et al. 1998, Marmitt et al. 2004), so no crossing is missed however thin.

#include "scanvdb/render/Filter.h"
#include "scanvdb/render/LinearSampler.h"
#include "scanvdb/render/VolumeScene.h"
#include <scanvdb/core/NameTable.h>

#include <openvdb/math/DDA.h>
#include <openvdb/math/Ray.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::render {

/// How a crossing bracketed by two march samples is refined.
/// None: the first sample at/above iso. Bisect: 10 halvings (error <= bracket/1024). Secant:
/// one linear interpolation between the bracketing values. Exact: the root of the refine
/// filter to ~1e-6 voxel (regula falsi, Anderson-Bjorck), or for Linear the exact cubic root per
/// cell.
enum class Refine { None, Bisect, Secant, Exact };

/// Fixed: fixedSteps equal steps across the clipped box (the course project's march,
/// docs/ORIGINS.md). Hdda: OpenVDB's math::VolumeHDDA over the active leaves/tiles dilated by the
/// filter apron (assumes inactive space reads below iso, true for a background below it).
/// HddaRange: a DDA over 8^3 leaf blocks that skips blocks whose value range, widened by their
/// neighbours, cannot contain the iso-value (correct for any background and tiles), and for the
/// trilinear march a DDA over the 2^3 sub-blocks of the others that skips those wholly below iso.
/// Every march samples at the same positions from the box entry, so skipping changes speed, not
/// hits.
enum class March { Fixed, Hdda, HddaRange };

inline constexpr core::NameTable<Refine, 4> kRefineNames{"refine",
                                                         "refinement",
                                                         {{{Refine::None, "none"},
                                                           {Refine::Bisect, "bisect"},
                                                           {Refine::Secant, "secant"},
                                                           {Refine::Exact, "exact"}}}};
inline constexpr core::NameTable<March, 3> kMarchNames{
    "march",
    "march",
    {{{March::Fixed, "fixed"}, {March::Hdda, "hdda"}, {March::HddaRange, "range"}}}};

struct IsoSettings {
    float iso = 0.5f;
    /// Index-space distance (voxels) between march samples inside candidate space.
    double step = 0.5;
    Refine refine = Refine::Exact;
    /// Filter sampled while marching (detection only).
    FilterKind marchFilter = FilterKind::Linear;
    /// Filter whose iso-surface the hit is refined onto. The prefiltered B-spline by default:
    /// on smooth fields its floor is ~100x below Catmull-Rom's at the same cost per ray, and
    /// on noise and thin shells it is within 1.5x of the best filter (docs/BENCHMARKS.md).
    FilterKind refineFilter = FilterKind::BSpline;
    March march = March::HddaRange;
    int fixedSteps = 256;
};

struct IsoHit {
    /// Ray parameter of the hit: the world distance for a normalised world direction.
    double t = 0;
    openvdb::Vec3d world, index;
    /// The ray's first point inside the box (its entry, or its origin when that lies inside)
    /// was already at/above iso: a cut-open face or a camera inside the surface. The hit is
    /// that point; callers count such hits apart.
    bool enteredInside = false;
};

/// What the march did, summed over an intersector's calls to intersect(): with the trace time,
/// where the time of a ray goes (docs/BENCHMARKS.md). Each count is one increment per step.
struct MarchCounts {
    /// 8^3 blocks the range march visited, and 2^3 sub-blocks it visited inside them.
    std::uint64_t blockSteps = 0, subBlockSteps = 0;
    /// Samples of a cubic filter (the refinement's, by default), and the 4^3 blocks they
    /// loaded (a sample in the cell of the one before reuses its block).
    std::uint64_t cubicSamples = 0, cubicLoads = 0;

    void add(const MarchCounts& o) {
        blockSteps += o.blockSteps;
        subBlockSteps += o.subBlockSteps;
        cubicSamples += o.cubicSamples;
        cubicLoads += o.cubicLoads;
    }
};

/// True when IsoIntersector::intersect() uses its @a reach argument under @a s: the range
/// march on trilinear samples (the default), whose entry sample and block walk both skip only
/// blocks whose range lies below iso.
inline bool usesReach(const IsoSettings& s) {
    return s.march == March::HddaRange && s.marchFilter == FilterKind::Linear &&
           !(s.refine == Refine::Exact && s.refineFilter == FilterKind::Linear);
}

/// @warning Not thread-safe (it owns accessors and scratch space): copy one per thread.
class IsoIntersector {
public:
    using Ray = openvdb::math::Ray<double>;

    IsoIntersector(const VolumeScene& scene, const IsoSettings& settings);
    IsoIntersector(const IsoIntersector& other);
    IsoIntersector& operator=(const IsoIntersector&) = delete;
    ~IsoIntersector();

    const IsoSettings& settings() const { return mSettings; }
    /// Counts since construction (a copy starts from zero).
    const MarchCounts& counts() const { return mCounts; }

    /// First crossing (value going from below iso to >= iso; a value exactly == iso is a hit)
    /// along @a worldRay within [t0, t1] clipped to the active box widened by half a voxel.
    /// Never throws; nullopt on a miss. Non-finite voxels read as far below iso.
    /// @param samples if given, incremented by the number of filter evaluations (a cell of the
    ///        exact trilinear walk counts as one).
    /// @param reach if given, world ray parameters outside which the ray meets no block whose
    ///        range reaches the iso-value (TileSpans::span()): the range march walks its blocks
    ///        from a voxel before it to a voxel after it. What it leaves out is blocks that it
    ///        skips anyway, so the hit is the same; other marches ignore it.
    std::optional<IsoHit> intersect(const Ray& worldRay, int* samples = nullptr,
                                    const Ray::TimeSpan* reach = nullptr);

    /// The 4^3 block of @a kind's data around @a cell (see sampleBlock()) when the one-block
    /// cache of cubic samples holds it, else nullptr. After an exact refinement onto a cubic
    /// it holds the hit's cell, so the normal there reuses it (GradientSampler::normal()).
    /// The pointer stays valid, and the block the cell's, until the next intersect().
    const float* cachedCubicBlock(FilterKind kind, const openvdb::Coord& cell) const {
        return kind == mCubicKind && kind != FilterKind::Linear && cell == mCubicCell ? mCubicBlock
                                                                                      : nullptr;
    }

private:
    /// The ray in index space: p(t) = mOrigin + t * mDir, t the world ray's parameter.
    struct IndexRay {
        openvdb::Vec3d origin, dir;
        /// 1 / dir per axis (0 where dir is 0), for the DDAs.
        openvdb::Vec3d invDir;
        double speed;
    };

    /// The march or refine filter's value at @a indexPos, in double: the cubics' root search
    /// needs more than a float's precision where the slope is shallow (see refine()).
    double sample(FilterKind kind, const openvdb::Vec3d& indexPos);
    /// A cubic filter's value, reusing the 4^3 block of the last cell sampled, read through
    /// @a acc (the grid's accessor, or the B-spline coefficients').
    template <typename Accessor>
    double sampleCubic(FilterKind kind, const Accessor& acc, const openvdb::Vec3d& indexPos);
    bool clipToBox(const IndexRay& ray, double& t0, double& t1) const;
    /// @a worldRay in index space (same parameter); false if it is degenerate.
    bool toIndex(const Ray& worldRay, IndexRay& ray) const;
    void collectSpans(const IndexRay& ray, double t0, double t1);
    /// HddaRange: a DDA over blocks, and inside each candidate block (for the trilinear
    /// march) a DDA over its sub-blocks, marching only where the iso-value can be reached.
    /// Its blocks are walked over [@a uStart, @a uStop] (within [0, @a tEnd]).
    std::optional<double> marchRanges(const IndexRay& ray, double tEnd, double dt, double uStart,
                                      double uStop);
    /// The march samples at u = i * dt (and the last at @a tEnd), the same positions for any
    /// skipping, that lie in [a, b]; the first at/above iso is refined.
    std::optional<double> marchSpan(const IndexRay& ray, double a, double b, double tEnd,
                                    double dt);
    std::optional<double> walkCells(const IndexRay& ray, double t0, double t1);
    std::optional<double> cellRoot(const IndexRay& ray, const openvdb::Coord& cell, double ta,
                                   double tb);
    /// Refines the crossing bracketed by march samples at @a a (below iso) and @a b (value
    /// @a fb at/above iso) within [tMin, tMax].
    double refine(const IndexRay& ray, double a, double b, double fb, double tMin, double tMax);

    const VolumeScene* mScene;
    /// The grid's map, held once: Transform::baseMap() returns a shared pointer by value, an
    /// atomic count update per ray that threads would contend on.
    openvdb::math::MapBase::ConstPtr mMap;
    IsoSettings mSettings;
    FloatAccessor mAcc;
    LinearSampler mLinear;
    std::unique_ptr<CoefficientAccessor> mCoeffAcc;
    /// For March::Hdda only (the scene builds the dilated topology on first use).
    std::unique_ptr<openvdb::tree::ValueAccessor<const openvdb::BoolTree>> mTopoAcc;
    std::vector<Ray::TimeSpan> mSpans;
    int mCount = 0;
    /// Index of the first march sample of this ray not taken yet (marchSpan()).
    double mNextSample = 0.0;
    MarchCounts mCounts;
    /// The 4^3 block of the last cubic sample's cell, and which filter's data it holds.
    openvdb::Coord mCubicCell{std::numeric_limits<int>::max()};
    FilterKind mCubicKind = FilterKind::Linear;
    float mCubicBlock[64];
};

} // namespace scanvdb::render
