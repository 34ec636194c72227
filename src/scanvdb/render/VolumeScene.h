#pragma once

/// @file VolumeScene.h
/// @brief The read-only, per-grid data every ray shares: the grid, its bounds and value range,
/// the leaf-level value ranges that let the march skip space, and lazily built companions
/// (B-spline coefficients, a gradient grid).
///
/// Everything here is iso-independent, so changing the iso-value costs no rebuild. The block
/// tables and the B-spline coefficients are built per 32^3 chunk when a ray first reaches it,
/// so a render builds them (and a grid read with its leaves on disk decodes them) where its
/// rays go, and its first frame waits for no more.

#include <scanvdb/volume/ValueRange.h>

#include <openvdb/openvdb.h>
#include <tbb/collaborative_call_once.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace scanvdb::render {

class BSplineCoefficients;

/// World AABB of the voxel cells of the index box @a index (widened by half a voxel, through
/// @a xform); an empty box for an empty one.
openvdb::BBoxd voxelWorldBounds(const openvdb::math::Transform& xform,
                                const openvdb::CoordBBox& index);

/// Leaves of @a tree whose values are in memory: all of them for a grid read whole, those
/// decoded so far for one read with its leaves left on disk (OpenVDB's delayed loading).
std::size_t leavesInMemory(const openvdb::FloatTree& tree);

/// How a VolumeScene is built; every field may stay unset.
struct SceneOptions {
    /// The box cameras fit (VolumeScene::framingBounds()); unset: the world bounds. A coarse copy
    /// of a grid passes its full-resolution grid's box, so that a preview and the final
    /// picture frame the volume alike.
    std::optional<openvdb::BBoxd> framing;
    /// The most bytes of march bricks kept (see VolumeScene::marchBrick()); unset: the larger of
    /// VolumeScene::kBrickBudgetFloor and a quarter of the memory of the grid's leaves that are
    /// in memory (not those a lazy read left on disk). Tests pass 0 to take the path a large
    /// grid takes.
    std::optional<std::size_t> brickBudget;
    /// The smallest and largest of every value of the grid (background, tiles, every leaf
    /// value), all of them finite, as a trusted record gives them (a file whose checksum
    /// proves it is the one scanvdb wrote: store::FloatGridRead::range). Set, the scene reads
    /// no leaf value before the first ray, so a grid read with its leaves left on disk stays
    /// so where no ray goes; unset, the scene measures them in one pass over every value and
    /// refuses any that is not finite.
    std::optional<volume::ValueRange> valueRange;
};

/// @warning Construction is not thread-safe; once built, every const method (including the
/// lazily built tables and companions) may be called from any number of threads: each part is
/// built once, by the first caller that needs it (callers that arrive meanwhile join its
/// parallel loops), and what a caller reads does not depend on which thread built it.
class VolumeScene {
public:
    /// Voxels per edge of a range block: an OpenVDB leaf.
    static constexpr int BlockLog2 = 3;
    /// Value range of a block, widened by the range of its 26 neighbour blocks, so it covers
    /// the support of any filter (apron <= 2 voxels) evaluated anywhere in the block.
    struct Range {
        float min, max;
    };

    /// Builds the bounds, the value range and the table of super-blocks (which of them hold
    /// leaves or tile boundaries; their block ranges come on first use). An empty grid is
    /// allowed (it renders empty). Throws scanvdb::Error for a non-affine (e.g. frustum) transform
    /// (rays are mapped to index space as straight lines), for a grid holding a NaN or Inf
    /// anywhere (voxel, tile or background), naming the first voxel: the renderer's one NaN
    /// policy is that no non-finite value reaches its kernels (render/Kernels.h); and for a
    /// grid whose coordinates reach beyond +-2^30 or whose active box is too sparse for its
    /// dense table of super-blocks (more than 64 entries per leaf, or per leaf's worth of
    /// tile, beyond a floor of 4096: two voxels 200,000 apart would need about 46 GB).
    explicit VolumeScene(openvdb::FloatGrid::ConstPtr grid, const SceneOptions& options = {});
    ~VolumeScene();
    VolumeScene(const VolumeScene&) = delete;
    VolumeScene& operator=(const VolumeScene&) = delete;

    const openvdb::FloatGrid& grid() const { return *mGrid; }
    openvdb::FloatGrid::ConstPtr gridPtr() const { return mGrid; }
    bool empty() const { return mIndexBounds.empty(); }

    /// World AABB of the index box of the active voxels widened by half a voxel (the voxel
    /// cells); an empty box for an empty grid.
    openvdb::BBoxd worldBounds() const { return mWorldBounds; }
    /// The box a camera fits when it is not placed explicitly (see the constructor).
    openvdb::BBoxd framingBounds() const { return mFraming ? *mFraming : mWorldBounds; }
    /// Active voxel bounding box (empty for an empty grid).
    openvdb::CoordBBox indexBounds() const { return mIndexBounds; }

    /// Range over the leaf voxel values (active or not: the sampler reads both), the tiles and
    /// the background.
    float minValue() const { return mMin; }
    float maxValue() const { return mMax; }

    /// Range of the block holding voxel @a ijk (see Range); blocks outside the table read as
    /// the background's range (there are only background and tiles there, and tiles outside
    /// the active box are inactive: the clip to the box never visits them).
    Range blockRange(const openvdb::Coord& ijk) const {
        const Super* s = superOf(ijk);
        if (!s)
            return mOutside;
        return s->busy < 0 ? s->constant : tables(*s, ijk).ranges[localIndex(ijk)];
    }

    /// blockRange() of the block holding @a ijk, with its subRanges() into @a sub, from one
    /// table lookup: the march asks both of every block it enters.
    Range blockRange(const openvdb::Coord& ijk, const Range** sub) const {
        const Super* s = superOf(ijk);
        if (!s || s->busy < 0) {
            *sub = nullptr;
            return s ? s->constant : mOutside;
        }
        const Tables& t = tables(*s, ijk);
        const size_t i = localIndex(ijk);
        *sub = t.subRanges(t.slot[i]);
        return t.ranges[i];
    }

    /// Voxels per edge of a fine range sub-block (2^SubLog2), and sub-blocks per block edge.
    static constexpr int SubLog2 = 1;
    static constexpr int SubPerBlock = 1 << (BlockLog2 - SubLog2);
    static constexpr int SubCount = SubPerBlock * SubPerBlock * SubPerBlock;

    /// Fine ranges of the block holding voxel @a ijk: SubCount ranges, sub-block (i, j, k) of
    /// the block at [(i * SubPerBlock + j) * SubPerBlock + k]. Each covers exactly the voxels
    /// that the trilinear cells of its sub-block read (s to s + 2^SubLog2 per axis; a sample on
    /// the far face reads only that face), so a march on trilinear samples skips a sub-block
    /// whose range cannot hold the iso-value without changing which sample first reaches it
    /// (up to the rounding of sample positions, ~1e-12 voxel). Measured on the MRI head, 2^3
    /// sub-blocks halve the samples per ray of a one-voxel slack and come within 1.4x of
    /// per-cell ranges at an eighth of their memory (512 bytes per leaf). nullptr for blocks
    /// whose (widened) range is a single value, which no iso-value can straddle.
    /// They are followed by their union, at [SubCount]: the range of the trilinear interpolant
    /// over the whole block, so that a trilinear march skips a block wholly below the iso-value
    /// without walking its sub-blocks (and with no second lookup).
    const Range* subRanges(const openvdb::Coord& ijk) const {
        const Range* sub = nullptr;
        blockRange(ijk, &sub);
        return sub;
    }

    /// Calls @a visit(box, range) for index boxes (of voxels) that together cover the block
    /// table, each with a range that holds every blockRange() within it: each block of the
    /// chunks built so far, each chunk not built yet (its range not known: all floats), and the
    /// table part of each super-block of one constant range. It builds and reads nothing, so it
    /// costs a frame's bounds (render/TileSpans.h) no leaf decode: they see what earlier rays
    /// built, and treat the rest as able to hold any value.
    void visitRangeBoxes(
        const std::function<void(const openvdb::CoordBBox& box, const Range& range)>& visit) const;

    /// Bricks always kept up to this many bytes, whatever the grid (see marchBrick()). On a
    /// grid read lazily it is the whole budget: bricks filled past it for leaves that a frame
    /// decodes cost the first frame more time than they save (docs/BENCHMARKS.md, "Brick
    /// budget").
    static constexpr std::size_t kBrickBudgetFloor = std::size_t(256) << 20;
    /// Voxels per edge of a march brick: a block and the next voxel above on each axis.
    static constexpr int BrickDim = (1 << BlockLog2) + 1;
    /// The voxel values [o, o + BrickDim) of the block holding voxel @a ijk (o its origin; x
    /// slowest, z fastest), for every block that has subRanges(), else nullptr. Every
    /// trilinear cell of the block reads its 2^3 corners from here: no tree lookups, and no
    /// slow path at the block's far faces (where a third of the cells cross into the next
    /// leaf). These are the voxels the fine ranges are computed from, kept while the bricks
    /// built so far fit the brick budget (the constructor's): past it a chunk keeps
    /// none, nullptr there, and the march reads the leaves (the same values, more slowly).
    const float* marchBrick(const openvdb::Coord& ijk) const {
        const Super* s = superOf(ijk);
        if (!s || s->busy < 0)
            return nullptr;
        const Tables& t = tables(*s, ijk);
        const std::int32_t slot = t.slot[localIndex(ijk)];
        return slot < 0 || t.bricks.empty()
                   ? nullptr
                   : &t.bricks[size_t(slot) * BrickDim * BrickDim * BrickDim];
    }

    /// Topology of the active voxels dilated by the widest filter apron (2 voxels), for the
    /// plain HDDA march (March::Hdda) over active nodes; built on first use (a dilation of every
    /// leaf: the default march never needs it).
    const openvdb::BoolTree& dilatedTopology() const;

    /// Cubic B-spline coefficients of the grid (render/BSplineCoefficients.h), each super-block
    /// built when a reader first reaches it.
    const BSplineCoefficients& bsplineCoefficients() const;
    /// The coefficients when a reader has asked for them (bsplineCoefficients()), else nullptr:
    /// statistics read them without building what a render did not use (an x-ray never does).
    const BSplineCoefficients* bsplineCoefficientsIfMade() const { return mBSplineMade.load(); }

    /// Estimated deviation of the noise on the grid's values (volume::estimateNoise()), measured
    /// once on first use; GradientKind::Auto weighs it against the gradient at each hit.
    double noiseSigma() const;

    /// World-space gradient grid (tools::gradient, second-order central differences through
    /// the transform) at the active voxels, built once on first use (see VolumeSceneGradient.cpp).
    const openvdb::Vec3SGrid& gradientGrid() const;

    /// Bytes held by the block tables, fine ranges and march bricks built so far (not the
    /// grid, nor the companions): they follow the leaves and tile boundaries that the reads
    /// reached, not the box.
    std::size_t tableBytes() const;

    /// Blocks per edge of a super-block (2^SuperLog2): the unit of the two-level block table,
    /// the 128^3 voxels of an OpenVDB level-1 internal node, so that the dense table of them
    /// stays small beside the leaves on sparse grids.
    static constexpr int SuperLog2 = 4;
    /// Blocks per edge of a chunk (2^ChunkLog2): the unit in which a busy super-block's tables
    /// are built on first use. Small, so that a render builds little beyond where its rays go
    /// (a chunk's ranges read its leaves and the ring of leaves around it): on the
    /// Visible-Human-size grid, 128^3 units built (and decoded) whole super-blocks behind the
    /// surface the rays stop at (docs/BENCHMARKS.md).
    static constexpr int ChunkLog2 = 2;

private:
    static constexpr int ChunkBlocks = 1 << (3 * ChunkLog2);
    static constexpr int ChunksPerSuper = 1 << (3 * (SuperLog2 - ChunkLog2));
    /// A super-block of the table: a constant range (no leaf and no tile boundary within a
    /// block of it, so all its blocks share one value; busy < 0), or the busy-th of the
    /// super-blocks whose chunks' Tables are built on first use.
    struct Super {
        std::int32_t busy;
        Range constant;
    };
    /// A chunk's tables: per block (localIndex()) its range and its slot (-1, or the place of
    /// its SubCount fine ranges and their union in sub, and of its march brick in bricks, which
    /// is empty where the budget was spent).
    struct Tables {
        Range ranges[ChunkBlocks];
        std::int32_t slot[ChunkBlocks];
        std::vector<Range> sub;
        std::vector<float> bricks;
        const Range* subRanges(std::int32_t s) const {
            return s < 0 ? nullptr : &sub[size_t(s) * (SubCount + 1)];
        }
    };
    /// The first-use state of a chunk of a busy super-block.
    struct Lazy {
        tbb::collaborative_once_flag once;
        std::unique_ptr<Tables> tables;
        std::atomic<const Tables*> ready{nullptr};
    };
    /// The tables of the chunk holding voxel @a ijk of busy super-block @a s, built now if no
    /// call has yet.
    const Tables& tables(const Super& s, const openvdb::Coord& ijk) const {
        const size_t chunk = size_t(s.busy) * ChunksPerSuper + chunkIndex(ijk);
        if (const Tables* t = mLazy[chunk].ready.load(std::memory_order_acquire))
            return *t;
        return buildTables(chunk);
    }
    const Tables& buildTables(size_t chunk) const;
    /// Voxel origin of chunk @a chunk of the busy super-blocks (its index in mLazy).
    openvdb::Coord chunkOrigin(size_t chunk) const;
    /// Voxel origin of block @a b (localIndex() order) of the chunk at @a chunkOrigin.
    static openvdb::Coord blockOrigin(const openvdb::Coord& chunkOrigin, int b);
    /// Block @a b (block coordinates) lies in the block table.
    bool inTable(const openvdb::Coord& b) const {
        return b.x() >= mBlockMin.x() && b.y() >= mBlockMin.y() && b.z() >= mBlockMin.z() &&
               b.x() < mBlockEnd.x() && b.y() < mBlockEnd.y() && b.z() < mBlockEnd.z();
    }
    /// Position in mSupers of super-block @a s (super-block coordinates, in the table), and back.
    size_t superIndex(const openvdb::Coord& s) const {
        const openvdb::Coord d = s - mSuperMin;
        return (size_t(d.x()) * mSuperDim.y() + d.y()) * mSuperDim.z() + d.z();
    }
    openvdb::Coord superCoord(size_t index) const {
        const size_t sy = size_t(mSuperDim.y()), sz = size_t(mSuperDim.z());
        return mSuperMin +
               openvdb::Coord(int(index / (sy * sz)), int((index / sz) % sy), int(index % sz));
    }
    /// The super-block holding voxel @a ijk, or nullptr outside the block table.
    const Super* superOf(const openvdb::Coord& ijk) const {
        const openvdb::Coord b(ijk.x() >> BlockLog2, ijk.y() >> BlockLog2, ijk.z() >> BlockLog2);
        if (!inTable(b))
            return nullptr;
        return &mSupers[superIndex(
            openvdb::Coord(b.x() >> SuperLog2, b.y() >> SuperLog2, b.z() >> SuperLog2))];
    }
    /// Position of voxel @a ijk's block within its chunk (x slowest, z fastest).
    static size_t localIndex(const openvdb::Coord& ijk) {
        constexpr int Mask = (1 << ChunkLog2) - 1;
        const int lx = (ijk.x() >> BlockLog2) & Mask, ly = (ijk.y() >> BlockLog2) & Mask,
                  lz = (ijk.z() >> BlockLog2) & Mask;
        return (size_t(lx) << (2 * ChunkLog2)) | (size_t(ly) << ChunkLog2) | size_t(lz);
    }
    /// Position of voxel @a ijk's chunk within its super-block (x slowest, z fastest).
    static size_t chunkIndex(const openvdb::Coord& ijk) {
        constexpr int L = SuperLog2 - ChunkLog2, Shift = BlockLog2 + ChunkLog2, Mask = (1 << L) - 1;
        const int cx = (ijk.x() >> Shift) & Mask, cy = (ijk.y() >> Shift) & Mask,
                  cz = (ijk.z() >> Shift) & Mask;
        return (size_t(cx) << (2 * L)) | (size_t(cy) << L) | size_t(cz);
    }
    void measureValueRange();
    /// Throws scanvdb::Error for a grid whose coordinates reach beyond +-2^30, or whose
    /// active box would need a super-block table far larger than its leaves and tiles.
    void requireRenderableExtent() const;
    void buildSuperTable();
    std::vector<char> markBusySupers() const;
    void buildChunkRanges(const openvdb::Coord& chunkOrigin, Range* out) const;
    void buildSubRanges(const openvdb::Coord& chunkOrigin, Tables& t) const;

    openvdb::FloatGrid::ConstPtr mGrid;
    openvdb::CoordBBox mIndexBounds;
    openvdb::BBoxd mWorldBounds;
    std::optional<openvdb::BBoxd> mFraming;
    float mMin = 0.f, mMax = 0.f;
    /// The block table covers blocks [mBlockMin, mBlockEnd) in super-blocks from mSuperMin.
    openvdb::Coord mBlockMin, mBlockEnd, mSuperMin, mSuperDim;
    std::vector<Super> mSupers;
    /// Super-block coordinates of the busy super-blocks, and the first-use state of their
    /// chunks (ChunksPerSuper per busy super-block, in chunkIndex() order).
    std::vector<openvdb::Coord> mBusy;
    std::unique_ptr<Lazy[]> mLazy;
    /// The brick budget, the bytes of bricks kept so far, and of all tables built so far.
    std::size_t mBrickBudget = 0;
    mutable std::atomic<std::size_t> mBrickBytes{0}, mTableBytes{0};
    Range mOutside{0.f, 0.f};
    mutable tbb::collaborative_once_flag mTopologyOnce;
    mutable std::unique_ptr<openvdb::BoolTree> mTopology;
    mutable std::once_flag mBSplineOnce, mGradientOnce, mNoiseOnce;
    mutable double mNoise = 0.0;
    mutable std::unique_ptr<BSplineCoefficients> mBSpline;
    mutable std::atomic<const BSplineCoefficients*> mBSplineMade{nullptr};
    mutable openvdb::Vec3SGrid::Ptr mGradient;
};

} // namespace scanvdb::render
