/// @file VolumeScene.cpp
/// @brief Bounds, value ranges and the lazily built B-spline companion of a VolumeScene.

#include <scanvdb/render/VolumeScene.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/Memory.h>
#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Filter.h>
#include <scanvdb/volume/NoiseEstimate.h>
#include <scanvdb/volume/NonFinite.h>
#include <scanvdb/volume/ValueRange.h>

#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace scanvdb::render {

namespace {

/// Widens @a r by @a v, or by the range @a n.
void include(VolumeScene::Range& r, float v);
void include(VolumeScene::Range& r, const VolumeScene::Range& n);

/// @a c times 2^@a log2 per axis: multiplied, not shifted, since coordinates may be negative.
openvdb::Coord timesPow2(const openvdb::Coord& c, int log2) {
    return openvdb::Coord(c.x() * (1 << log2), c.y() * (1 << log2), c.z() * (1 << log2));
}

/// Range of one 8^3 block: its leaf's 512 values, or the tile/background value covering it.
VolumeScene::Range rawBlockRange(const openvdb::FloatGrid::ConstAccessor& acc,
                                 const openvdb::Coord& origin);

/// The fine ranges of the block at @a origin (see VolumeScene::subRanges()): a min/max filter
/// of width 2^SubLog2 + 1 and stride 2^SubLog2 over the block's voxels and the next voxel
/// above, separably along z, y, x.
void subBlockRanges(const float* brick, VolumeScene::Range* out);

} // namespace

VolumeScene::VolumeScene(openvdb::FloatGrid::ConstPtr grid, const SceneOptions& options)
    : mGrid(std::move(grid)), mFraming(options.framing) {
    if (!mGrid)
        throw Error("volume", "no grid given");
    if (!mGrid->transform().isLinear()) {
        throw Error(mGrid->getName(), "the renderer needs an affine transform; this grid has a "
                                      "non-linear (frustum) transform");
    }
    const float background = mGrid->background();
    mOutside = Range{background, background};
    if (options.valueRange) {
        mMin = options.valueRange->min;
        mMax = options.valueRange->max;
        if (!(std::isfinite(mMin) && std::isfinite(mMax) && mMin <= background &&
              background <= mMax))
            throw Error(mGrid->getName(), "the value range given for the grid does not hold its "
                                          "background");
    } else {
        measureValueRange();
    }
    mIndexBounds = mGrid->evalActiveVoxelBoundingBox();
    if (mGrid->empty() || mIndexBounds.empty()) {
        mIndexBounds = openvdb::CoordBBox();
        mWorldBounds = openvdb::BBoxd();
        return;
    }
    requireRenderableExtent();
    mWorldBounds = voxelWorldBounds(mGrid->transform(), mIndexBounds);
    // The bricks copy the candidate blocks' voxels (1.4x a leaf's bytes each): kept while they
    // are a small part of the leaf memory the process holds, else the march reads the leaves
    // (the same values, more slowly). A grid read lazily holds none of its leaves yet: the
    // leaves a frame decodes are a fraction of all, so a share of all would be too much.
    const std::size_t resident =
        leavesInMemory(mGrid->tree()) * openvdb::FloatTree::LeafNodeType::SIZE * sizeof(float);
    mBrickBudget = options.brickBudget.value_or(std::max(kBrickBudgetFloor, resident / 4));
    buildSuperTable();
}

void VolumeScene::measureValueRange() {
    // One pass over every value for the range and the renderer's one NaN policy
    // (render/Kernels.h: no non-finite value reaches a kernel); a grid that breaks it is
    // looked at again, for the message that names its first such voxel.
    const volume::ValueScan scan = volume::scanValues(*mGrid);
    if (!scan.finite)
        volume::requireFinite(*mGrid, "");
    mMin = scan.min;
    mMax = scan.max;
}

std::size_t leavesInMemory(const openvdb::FloatTree& tree) {
    std::size_t n = 0;
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)
        n += leaf->buffer().isOutOfCore() ? 0 : 1;
    return n;
}

openvdb::BBoxd voxelWorldBounds(const openvdb::math::Transform& xform,
                                const openvdb::CoordBBox& index) {
    openvdb::BBoxd world;
    if (index.empty())
        return world;
    const openvdb::Vec3d lo = index.min().asVec3d() - openvdb::Vec3d(0.5);
    const openvdb::Vec3d hi = index.max().asVec3d() + openvdb::Vec3d(0.5);
    for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d corner(c & 4 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(),
                                    c & 1 ? hi.z() : lo.z());
        world.expand(xform.indexToWorld(corner));
    }
    return world;
}

void VolumeScene::requireRenderableExtent() const {
    // The tables and the prefilter compute coordinates a few leaves beyond the data, in int.
    // Every leaf, active or not (evalLeafBoundingBox() sees only leaves with active voxels).
    openvdb::CoordBBox all = mIndexBounds;
    for (auto leaf = mGrid->tree().cbeginLeaf(); leaf; ++leaf)
        all.expand(leaf->getNodeBoundingBox());
    constexpr int Limit = 1 << 30;
    for (int a = 0; a < 3; ++a) {
        if (all.min()[a] < -Limit || all.max()[a] > Limit) {
            throw Error(mGrid->getName(), "voxel coordinates beyond +-2^30 (" +
                                              std::to_string(all.min()[a]) + " to " +
                                              std::to_string(all.max()[a]) + "): not rendered");
        }
    }
    // The super-block table is dense over the active box (12 bytes per 128^3 voxels): a box
    // that few leaves and tiles leave nearly empty would make it far larger than the grid.
    // (Extents in 64 bits, so that no bound near the limit can overflow them.)
    std::int64_t extent[3];
    double supers = 1.0;
    for (int a = 0; a < 3; ++a) {
        extent[a] = std::int64_t(mIndexBounds.max()[a]) - mIndexBounds.min()[a] + 1;
        supers *= double(extent[a]) / double(1 << (SuperLog2 + BlockLog2)) + 2.0;
    }
    double allowed = 4096.0 + 64.0 * double(mGrid->tree().leafCount());
    auto tile = mGrid->tree().cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (tile.isValueOn() || *tile != mGrid->background())
            allowed += 64.0 * (double(tile.getVoxelCount()) /
                                   double(openvdb::FloatTree::LeafNodeType::NUM_VOXELS) +
                               1.0);
    }
    if (supers > allowed) {
        throw Error(mGrid->getName(),
                    "the active voxels span " + std::to_string(extent[0]) + "x" +
                        std::to_string(extent[1]) + "x" + std::to_string(extent[2]) +
                        " voxels for " + std::to_string(mGrid->tree().leafCount()) +
                        " leaves: too sparse to render (the renderer's block table would take " +
                        std::to_string(std::llround(supers * double(sizeof(Super)) / 1e6)) +
                        " MB)");
    }
}

void VolumeScene::buildSuperTable() {
    // The table covers the blocks touching the active box widened by one block. Each block's
    // Range is its raw range widened by its 26 neighbours inside the table (every filter's
    // apron is under one block). It has two levels so that its memory follows the data: a
    // super-block with no leaf and no tile boundary within a block of it holds one value, and
    // stores one Range; only the others store their blocks.
    constexpr int Margin = 1 << BlockLog2;
    const openvdb::Coord bmin((mIndexBounds.min().x() - Margin) >> BlockLog2,
                              (mIndexBounds.min().y() - Margin) >> BlockLog2,
                              (mIndexBounds.min().z() - Margin) >> BlockLog2);
    const openvdb::Coord bmax((mIndexBounds.max().x() + Margin) >> BlockLog2,
                              (mIndexBounds.max().y() + Margin) >> BlockLog2,
                              (mIndexBounds.max().z() + Margin) >> BlockLog2);
    mBlockMin = bmin;
    mBlockEnd = bmax + openvdb::Coord(1);
    mSuperMin = openvdb::Coord(bmin.x() >> SuperLog2, bmin.y() >> SuperLog2, bmin.z() >> SuperLog2);
    mSuperDim =
        openvdb::Coord(bmax.x() >> SuperLog2, bmax.y() >> SuperLog2, bmax.z() >> SuperLog2) -
        mSuperMin + openvdb::Coord(1);
    const std::vector<char> busy = markBusySupers();
    mSupers.assign(busy.size(), Super{-1, mOutside});
    auto acc = mGrid->getConstAccessor();
    for (size_t s = 0; s < busy.size(); ++s) {
        const openvdb::Coord super = superCoord(s);
        if (busy[s]) {
            mSupers[s].busy = std::int32_t(mBusy.size());
            mBusy.push_back(super);
        } else {
            // One value over the super-block's blocks in the table; sampled there, since the
            // part outside the table was not looked at and may hold another.
            const openvdb::Coord first =
                openvdb::Coord::maxComponent(timesPow2(super, SuperLog2), mBlockMin);
            const float v = acc.getValue(timesPow2(first, BlockLog2));
            mSupers[s].constant = Range{v, v};
        }
    }
    mLazy = std::make_unique<Lazy[]>(mBusy.size() * ChunksPerSuper);
}

const VolumeScene::Tables& VolumeScene::buildTables(size_t chunk) const {
    Lazy& lazy = mLazy[chunk];
    tbb::collaborative_call_once(lazy.once, [&] {
        auto t = std::make_unique<Tables>();
        const openvdb::Coord origin = chunkOrigin(chunk);
        buildChunkRanges(origin, t->ranges);
        buildSubRanges(origin, *t);
        mTableBytes.fetch_add(sizeof(Tables) + t->sub.size() * sizeof(Range) +
                                  t->bricks.size() * sizeof(float),
                              std::memory_order_relaxed);
        lazy.tables = std::move(t);
        lazy.ready.store(lazy.tables.get(), std::memory_order_release);
    });
    return *lazy.ready.load(std::memory_order_acquire);
}

openvdb::Coord VolumeScene::chunkOrigin(size_t chunk) const {
    constexpr int L = SuperLog2 - ChunkLog2, Mask = (1 << L) - 1;
    const int c = int(chunk % ChunksPerSuper);
    return timesPow2(mBusy[chunk / ChunksPerSuper], SuperLog2 + BlockLog2) +
           timesPow2(openvdb::Coord(c >> (2 * L), (c >> L) & Mask, c & Mask),
                     ChunkLog2 + BlockLog2);
}

openvdb::Coord VolumeScene::blockOrigin(const openvdb::Coord& chunkOrigin, int b) {
    constexpr int Mask = (1 << ChunkLog2) - 1;
    return chunkOrigin +
           timesPow2(openvdb::Coord(b >> (2 * ChunkLog2), (b >> ChunkLog2) & Mask, b & Mask),
                     BlockLog2);
}

std::vector<char> VolumeScene::markBusySupers() const {
    std::vector<char> busy(size_t(mSuperDim.x()) * mSuperDim.y() * mSuperDim.z(), 0);
    // Marks the super-blocks holding a table block of @a blocks that is not in @a interior.
    const openvdb::CoordBBox table(mBlockMin, mBlockEnd - openvdb::Coord(1));
    auto mark = [&](openvdb::CoordBBox blocks, const openvdb::CoordBBox& interior) {
        blocks.intersect(table);
        if (blocks.empty())
            return;
        const openvdb::CoordBBox supers = blocks >> size_t(SuperLog2);
        for (auto it = supers.begin(); it; ++it) {
            const openvdb::Coord s0 = timesPow2(*it, SuperLog2);
            if (interior.isInside(openvdb::CoordBBox(s0, s0.offsetBy((1 << SuperLog2) - 1))))
                continue;
            busy[superIndex(*it)] = 1;
        }
    };
    // A leaf changes the ranges of the blocks within one block of it.
    for (auto leaf = mGrid->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord b = leaf->origin() >> size_t(BlockLog2);
        mark(openvdb::CoordBBox(b.offsetBy(-1), b.offsetBy(1)), openvdb::CoordBBox());
    }
    // A tile of another value than the background changes the ranges along its boundary: the
    // blocks within one block of its faces, inside or out. Deeper inside, it is constant. A
    // face whose other side is a tile of the same value, at the tile's level or above (tiles
    // are aligned to their size, so that one covers the whole face), is no boundary: a solid
    // of many equal tiles marks only its outer faces, not every face between its tiles.
    const float background = mGrid->background();
    auto acc = mGrid->getConstAccessor();
    auto tile = mGrid->tree().cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (*tile == background)
            continue;
        openvdb::CoordBBox voxels;
        tile.getBoundingBox(voxels);
        const int depth = int(tile.getDepth());
        const openvdb::CoordBBox box = voxels >> size_t(BlockLog2);
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                openvdb::Coord beyond = voxels.min();
                beyond[a] = side ? voxels.max()[a] + 1 : voxels.min()[a] - 1;
                const int d = acc.getValueDepth(beyond);
                if (d >= 0 && d <= depth && acc.getValue(beyond) == *tile)
                    continue;
                // The blocks within one block of this face, inside and out, along its whole
                // extent widened by a block.
                openvdb::CoordBBox band(box.min().offsetBy(-1), box.max().offsetBy(1));
                const int face = side ? box.max()[a] : box.min()[a];
                band.min()[a] = face - 1;
                band.max()[a] = face + 1;
                mark(band, openvdb::CoordBBox());
            }
    }
    // The tables of the busy super-blocks (their chunks' slots now, their blocks when first
    // reached) are the scene's memory: a small file of large tiles can ask for more than the
    // machine has; say so before allocating.
    const double busyCount = double(std::count(busy.begin(), busy.end(), char(1)));
    core::requireMemory(double(busy.size()) * sizeof(Super) +
                            busyCount * (sizeof(openvdb::Coord) + ChunksPerSuper * sizeof(Lazy)),
                        "the renderer's block tables", mGrid->getName());
    return busy;
}

void VolumeScene::buildChunkRanges(const openvdb::Coord& chunkOrigin, Range* out) const {
    // Raw ranges of the chunk's blocks and the ring of blocks around it; blocks outside the
    // table are left out of the widening (as an empty range).
    constexpr int S = 1 << ChunkLog2, R = S + 2;
    std::vector<Range> raw(size_t(R) * R * R, Range{FLT_MAX, -FLT_MAX});
    const openvdb::Coord b0 = chunkOrigin >> size_t(BlockLog2);
    tbb::parallel_for(0, R, [&](int i) {
        auto acc = mGrid->getConstAccessor();
        for (int j = 0; j < R; ++j)
            for (int k = 0; k < R; ++k) {
                const openvdb::Coord b = b0 + openvdb::Coord(i - 1, j - 1, k - 1);
                if (inTable(b))
                    raw[(size_t(i) * R + j) * R + k] = rawBlockRange(acc, timesPow2(b, BlockLog2));
            }
    });
    tbb::parallel_for(0, S, [&](int i) {
        for (int j = 0; j < S; ++j)
            for (int k = 0; k < S; ++k) {
                Range w{FLT_MAX, -FLT_MAX};
                for (int di = 0; di < 3; ++di)
                    for (int dj = 0; dj < 3; ++dj)
                        for (int dk = 0; dk < 3; ++dk)
                            include(w, raw[(size_t(i + di) * R + j + dj) * R + k + dk]);
                // Blocks outside the table are never read; keep their entry well-formed.
                if (!inTable(b0 + openvdb::Coord(i, j, k)))
                    w = mOutside;
                out[(size_t(i) << (2 * ChunkLog2)) | (size_t(j) << ChunkLog2) | size_t(k)] = w;
            }
    });
}

void VolumeScene::buildSubRanges(const openvdb::Coord& chunkOrigin, Tables& t) const {
    // Only blocks some iso-value could straddle get fine ranges (the others are skipped whole).
    std::vector<openvdb::Coord> origins; // of the slots' blocks, in slot order
    for (int b = 0; b < ChunkBlocks; ++b) {
        t.slot[b] = -1;
        if (!(t.ranges[b].min < t.ranges[b].max))
            continue;
        t.slot[b] = std::int32_t(origins.size());
        origins.push_back(blockOrigin(chunkOrigin, b));
    }
    t.sub.resize(origins.size() * (SubCount + 1));
    // Bricks while the budget lasts: reserved before they are filled, so that threads building
    // at once never hold more than the budget together.
    constexpr size_t BrickFloats = BrickDim * BrickDim * BrickDim;
    const size_t need = origins.size() * BrickFloats * sizeof(float);
    const bool keep = mBrickBytes.fetch_add(need, std::memory_order_relaxed) + need <= mBrickBudget;
    if (keep)
        t.bricks.resize(origins.size() * BrickFloats);
    else
        mBrickBytes.fetch_sub(need, std::memory_order_relaxed);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                          auto acc = mGrid->getConstAccessor();
                          float scratch[BrickFloats];
                          for (size_t slot = r.begin(); slot != r.end(); ++slot) {
                              Range* sub = &t.sub[slot * (SubCount + 1)];
                              float* brick = keep ? &t.bricks[slot * BrickFloats] : scratch;
                              loadBlock(acc, origins[slot], BrickDim, brick);
                              subBlockRanges(brick, sub);
                              Range all = sub[0];
                              for (int i = 1; i < SubCount; ++i)
                                  include(all, sub[i]);
                              sub[SubCount] = all;
                          }
                      });
}

void VolumeScene::visitRangeBoxes(
    const std::function<void(const openvdb::CoordBBox&, const Range&)>& visit) const {
    if (empty())
        return;
    const openvdb::CoordBBox table(timesPow2(mBlockMin, BlockLog2),
                                   timesPow2(mBlockEnd, BlockLog2).offsetBy(-1));
    const Range unknown{-FLT_MAX, FLT_MAX};
    constexpr int ChunkVoxels = 1 << (ChunkLog2 + BlockLog2), BlockVoxels = 1 << BlockLog2;
    for (size_t s = 0; s < mSupers.size(); ++s) {
        const Super& super = mSupers[s];
        if (super.busy < 0) {
            const openvdb::Coord superOrigin = timesPow2(superCoord(s), SuperLog2 + BlockLog2);
            openvdb::CoordBBox box(superOrigin,
                                   superOrigin.offsetBy((1 << (SuperLog2 + BlockLog2)) - 1));
            box.intersect(table);
            visit(box, super.constant);
            continue;
        }
        for (int c = 0; c < ChunksPerSuper; ++c) {
            const size_t chunk = size_t(super.busy) * ChunksPerSuper + size_t(c);
            const openvdb::Coord origin = chunkOrigin(chunk);
            const Tables* t = mLazy[chunk].ready.load(std::memory_order_acquire);
            if (!t) {
                openvdb::CoordBBox box(origin, origin.offsetBy(ChunkVoxels - 1));
                box.intersect(table);
                if (!box.empty())
                    visit(box, unknown);
                continue;
            }
            for (int b = 0; b < ChunkBlocks; ++b) {
                const openvdb::Coord o = blockOrigin(origin, b);
                if (table.isInside(o))
                    visit(openvdb::CoordBBox(o, o.offsetBy(BlockVoxels - 1)), t->ranges[b]);
            }
        }
    }
}

std::size_t VolumeScene::tableBytes() const {
    return mSupers.size() * sizeof(Super) +
           mBusy.size() * (sizeof(openvdb::Coord) + ChunksPerSuper * sizeof(Lazy)) +
           mTableBytes.load(std::memory_order_relaxed);
}

VolumeScene::~VolumeScene() = default;

const openvdb::BoolTree& VolumeScene::dilatedTopology() const {
    tbb::collaborative_call_once(mTopologyOnce, [this] {
        auto topology =
            std::make_unique<openvdb::BoolTree>(mGrid->tree(), false, openvdb::TopologyCopy());
        if (!empty())
            openvdb::tools::dilateActiveValues(*topology, filterApron(FilterKind::CatmullRom),
                                               openvdb::tools::NN_FACE_EDGE_VERTEX,
                                               openvdb::tools::IGNORE_TILES);
        mTopology = std::move(topology);
    });
    return *mTopology;
}

double VolumeScene::noiseSigma() const {
    std::call_once(mNoiseOnce, [this] { mNoise = volume::estimateNoise(*mGrid); });
    return mNoise;
}

const BSplineCoefficients& VolumeScene::bsplineCoefficients() const {
    std::call_once(mBSplineOnce, [this] {
        mBSpline = std::make_unique<BSplineCoefficients>(*mGrid);
        mBSplineMade.store(mBSpline.get());
    });
    return *mBSpline;
}

namespace {

void include(VolumeScene::Range& r, float v) {
    r.min = std::min(r.min, v);
    r.max = std::max(r.max, v);
}

void include(VolumeScene::Range& r, const VolumeScene::Range& n) {
    r.min = std::min(r.min, n.min);
    r.max = std::max(r.max, n.max);
}

VolumeScene::Range rawBlockRange(const openvdb::FloatGrid::ConstAccessor& acc,
                                 const openvdb::Coord& origin) {
    if (const auto* leaf = acc.probeConstLeaf(origin)) {
        const float* data = leaf->buffer().data();
        VolumeScene::Range r{FLT_MAX, -FLT_MAX};
        for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i) {
            include(r, data[i]);
        }
        if (r.max < r.min)
            r.max = r.min;
        return r;
    }
    VolumeScene::Range r{FLT_MAX, -FLT_MAX};
    include(r, acc.getValue(origin));
    if (r.max < r.min)
        r.max = r.min;
    return r;
}

void subBlockRanges(const float* v, VolumeScene::Range* out) {
    constexpr int S = 1 << VolumeScene::SubLog2, M = VolumeScene::SubPerBlock;
    constexpr int W = S + 1;                 // window: [s, s + S]
    constexpr int N = VolumeScene::BrickDim; // voxels [o, o + 8]
    VolumeScene::Range z[N * N * M], y[N * M * M];
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j)
            for (int k = 0; k < M; ++k) {
                VolumeScene::Range r{FLT_MAX, -FLT_MAX};
                for (int w = 0; w < W; ++w)
                    include(r, v[(i * N + j) * N + k * S + w]);
                z[(i * N + j) * M + k] = r;
            }
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < M; ++j)
            for (int k = 0; k < M; ++k) {
                VolumeScene::Range r{FLT_MAX, -FLT_MAX};
                for (int w = 0; w < W; ++w)
                    include(r, z[(i * N + j * S + w) * M + k]);
                y[(i * M + j) * M + k] = r;
            }
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < M; ++j)
            for (int k = 0; k < M; ++k) {
                VolumeScene::Range r{FLT_MAX, -FLT_MAX};
                for (int w = 0; w < W; ++w)
                    include(r, y[((i * S + w) * M + j) * M + k]);
                if (r.max < r.min)
                    r.max = r.min;
                out[(i * M + j) * M + k] = r;
            }
}

} // namespace

} // namespace scanvdb::render
