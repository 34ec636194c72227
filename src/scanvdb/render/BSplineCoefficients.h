#pragma once

/// @file BSplineCoefficients.h
/// @brief The coefficients of the cubic B-spline that interpolates a grid: for the whole grid
/// at once (prefilterBSpline()), or one super-block at a time on first use
/// (BSplineCoefficients), so that a render computes them only where its rays reach.
///
/// Both come from the same prefilter (Unser's recursive filter along z, y, x over runs of
/// leaves), so they hold the same numbers: the lazy form runs it on a window two leaves wider
/// than its super-block on every side, which cuts a line 16 voxels away at the least, where
/// the filter's response has decayed to 0.268^16 (7e-10), below float rounding.

#include <openvdb/openvdb.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <tbb/collaborative_call_once.h>

#include <unordered_map>
#include <vector>

namespace scanvdb::render {

/// Cubic B-spline coefficients whose B-spline interpolates @a grid at every voxel (Unser's
/// recursive prefilter along x, y, z). Sparse: the signal (value minus background) lives in
/// the grid's leaves and in its tiles of another value (within the active box), so the
/// coefficients are computed on those leaves dilated by two leaves (the prefilter's response
/// decays as 0.268^k: 4e-10 at 16 voxels) and equal the background beyond. Time and memory
/// follow the leaves, not the bounding box: two voxels far apart cost two neighbourhoods.
/// Iso-independent. The whole grid in one call: the reference that BSplineCoefficients is
/// tested against, and the form for a caller that wants an OpenVDB grid.
openvdb::FloatGrid::Ptr prefilterBSpline(const openvdb::FloatGrid& grid);

/// The coefficients prefilterBSpline() computes, built per super-block (32^3 voxels) when
/// something first reads there: a render of a large grid computes and holds them only around
/// the leaves its rays reach, and its first frame does not wait for the whole grid. Read them
/// through a CoefficientAccessor.
/// @warning Construction is not thread-safe; once built, leaf(), buildAll() and the counts may
/// be called from any number of threads: each super-block is built once, by the first caller
/// (callers that arrive meanwhile join its parallel loops, tbb::collaborative_call_once), and
/// what a caller gets does not depend on the order.
class BSplineCoefficients {
public:
    /// Voxels per edge of a super-block, as a power of two. Each is computed on a window two
    /// leaves wider on every side (64^3 voxels for 32^3), so a smaller one costs more per
    /// coefficient but builds less beyond where rays go: on the MRI head's first frame and on
    /// the Visible-Human-size grid, 32^3 built less than 128^3 did, in less time
    /// (docs/BENCHMARKS.md, "Lazy reads").
    static constexpr int SuperLog2 = 5;

    /// Notes which super-blocks hold coefficients other than the background (a walk of the
    /// leaf origins and of the tiles); computes none. The grid must outlive this.
    explicit BSplineCoefficients(const openvdb::FloatGrid& grid);
    ~BSplineCoefficients();
    BSplineCoefficients(const BSplineCoefficients&) = delete;
    BSplineCoefficients& operator=(const BSplineCoefficients&) = delete;

    float background() const { return mBackground; }

    /// The 512 coefficients of the leaf holding voxel @a ijk, in OpenVDB's leaf order, or
    /// nullptr where every coefficient of that leaf is the background. Builds the leaf's
    /// super-block first if no call has yet. May throw std::bad_alloc while building.
    const float* leaf(const openvdb::Coord& ijk) const;

    /// Builds every super-block not yet built (in parallel): for a caller that times what
    /// follows, or that reads every leaf anyway.
    void buildAll() const;

    /// Super-blocks that hold coefficients, and how many of them are built.
    std::size_t superBlocks() const { return mCount; }
    std::size_t builtSuperBlocks() const { return mBuilt.load(std::memory_order_relaxed); }
    /// Bytes held by the super-blocks built so far.
    std::size_t bytes() const { return mBytes.load(std::memory_order_relaxed); }

private:
    struct Block;
    struct Super;
    struct CoordHash {
        std::size_t operator()(const openvdb::Coord& c) const { return c.hash<20>(); }
    };
    const Block* block(Super& s) const;
    void build(Super& s) const;

    const openvdb::FloatGrid* mGrid;
    float mBackground;
    openvdb::CoordBBox mActive;
    /// Super-block coordinates (voxel >> SuperLog2) to their place in mSupers.
    std::unordered_map<openvdb::Coord, std::size_t, CoordHash> mIndex;
    std::unique_ptr<Super[]> mSupers;
    std::size_t mCount = 0;
    mutable std::atomic<std::size_t> mBuilt{0}, mBytes{0};
};

/// Reads a BSplineCoefficients as the filters read a grid (see Filter.h's loadBlock()): the
/// coefficients of a leaf, or the background where it has none. Caches the last leaf, as an
/// OpenVDB accessor does.
/// @warning One per thread: the cache is not shared.
class CoefficientAccessor {
public:
    explicit CoefficientAccessor(const BSplineCoefficients& coefficients)
        : mCoefficients(&coefficients) {}

    /// BSplineCoefficients::leaf() of the leaf holding @a ijk.
    const float* probeLeaf(const openvdb::Coord& ijk) const {
        const openvdb::Coord origin(ijk.x() & ~7, ijk.y() & ~7, ijk.z() & ~7);
        if (origin != mOrigin) {
            mOrigin = origin;
            mLeaf = mCoefficients->leaf(origin);
        }
        return mLeaf;
    }
    /// The coefficient at voxel @a ijk.
    float getValue(const openvdb::Coord& ijk) const {
        const float* leaf = probeLeaf(ijk);
        return leaf ? leaf[((ijk.x() & 7) << 6) | ((ijk.y() & 7) << 3) | (ijk.z() & 7)]
                    : mCoefficients->background();
    }

private:
    const BSplineCoefficients* mCoefficients;
    /// The last leaf read (its origin, never a multiple of 8 at first) and its coefficients.
    mutable openvdb::Coord mOrigin = openvdb::Coord::max();
    mutable const float* mLeaf = nullptr;
};

} // namespace scanvdb::render
