/// @file VolumeScene.cpp
/// @brief Bounds, value ranges and the lazily built B-spline companion of a VolumeScene.

#include <scanvdb/render/VolumeScene.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/render/Filter.h>
#include <scanvdb/volume/NonFinite.h>

#include <openvdb/tools/Morphology.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace scanvdb::render {

namespace {

/// Widens @a r by @a v.
void include(VolumeScene::Range& r, float v);

/// Range of one 8^3 block: its leaf's 512 values, or the tile/background value covering it.
VolumeScene::Range rawBlockRange(const openvdb::FloatGrid::ConstAccessor& acc,
                                 const openvdb::Coord& origin);

/// Each block's range widened by the ranges of its 26 neighbours (those inside the table), over
/// a table of @a dim blocks (x slowest, z fastest).
std::vector<VolumeScene::Range> widenByNeighbours(const std::vector<VolumeScene::Range>& in,
                                                  const openvdb::Coord& dim);

/// The fine ranges of the block at @a origin (see VolumeScene::subRanges()): a min/max filter
/// of width 2^SubLog2 + 1 and stride 2^SubLog2 over the block's voxels and the next voxel
/// above, separably along z, y, x.
void subBlockRanges(const float* brick, VolumeScene::Range* out);

} // namespace

VolumeScene::VolumeScene(openvdb::FloatGrid::ConstPtr grid) : mGrid(std::move(grid)) {
    if (!mGrid)
        throw Error("volume", "no grid given");
    if (!mGrid->transform().isLinear()) {
        throw Error(mGrid->getName(), "the renderer needs an affine transform; this grid has a "
                                      "non-linear (frustum) transform");
    }
    // The renderer's one NaN policy (render/Kernels.h): no non-finite value reaches a kernel.
    volume::requireFinite(*mGrid, "");
    measureValueRange();
    mTopology = std::make_unique<openvdb::BoolTree>(mGrid->tree(), false, openvdb::TopologyCopy());
    mIndexBounds = mGrid->evalActiveVoxelBoundingBox();
    if (mGrid->empty() || mIndexBounds.empty()) {
        mIndexBounds = openvdb::CoordBBox();
        mWorldBounds = openvdb::BBoxd();
        return;
    }
    openvdb::tools::dilateActiveValues(*mTopology, filterApron(FilterKind::CatmullRom),
                                       openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::IGNORE_TILES);
    buildBounds();
    buildBlockRanges();
    buildSubRanges();
}

void VolumeScene::measureValueRange() {
    const openvdb::FloatTree& tree = mGrid->tree();
    const float background = mGrid->background();
    mOutside = Range{background, background};
    Range r{background, background};
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        const float* data = leaf->buffer().data();
        for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i)
            include(r, data[i]);
    }
    auto tile = tree.cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile)
        include(r, *tile);
    mMin = r.min;
    mMax = r.max;
}

void VolumeScene::buildBounds() {
    const openvdb::Vec3d lo = mIndexBounds.min().asVec3d() - openvdb::Vec3d(0.5);
    const openvdb::Vec3d hi = mIndexBounds.max().asVec3d() + openvdb::Vec3d(0.5);
    mWorldBounds = openvdb::BBoxd();
    for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d corner(c & 4 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(),
                                    c & 1 ? hi.z() : lo.z());
        mWorldBounds.expand(mGrid->transform().indexToWorld(corner));
    }
}

void VolumeScene::buildBlockRanges() {
    // Raw ranges over the blocks touching the active box widened by one block; each block's
    // Range is its raw range widened by its 26 neighbours (every filter's apron is under one
    // block).
    constexpr int Margin = 1 << BlockLog2;
    const openvdb::Coord bmin((mIndexBounds.min().x() - Margin) >> BlockLog2,
                              (mIndexBounds.min().y() - Margin) >> BlockLog2,
                              (mIndexBounds.min().z() - Margin) >> BlockLog2);
    const openvdb::Coord bmax((mIndexBounds.max().x() + Margin) >> BlockLog2,
                              (mIndexBounds.max().y() + Margin) >> BlockLog2,
                              (mIndexBounds.max().z() + Margin) >> BlockLog2);
    mBlockMin = bmin;
    mBlockDim = bmax - bmin + openvdb::Coord(1);
    const int nx = mBlockDim.x(), ny = mBlockDim.y(), nz = mBlockDim.z();
    std::vector<Range> raw(size_t(nx) * ny * nz);
    tbb::parallel_for(tbb::blocked_range<int>(0, nx), [&](const tbb::blocked_range<int>& r) {
        auto acc = mGrid->getConstAccessor();
        for (int i = r.begin(); i != r.end(); ++i)
            for (int j = 0; j < ny; ++j)
                for (int k = 0; k < nz; ++k) {
                    // Multiplied, not shifted: block coordinates may be negative.
                    const openvdb::Coord origin((bmin.x() + i) * (1 << BlockLog2),
                                                (bmin.y() + j) * (1 << BlockLog2),
                                                (bmin.z() + k) * (1 << BlockLog2));
                    raw[(size_t(i) * ny + j) * nz + k] = rawBlockRange(acc, origin);
                }
    });
    mRanges = widenByNeighbours(raw, mBlockDim);
}

void VolumeScene::buildSubRanges() {
    // Only blocks some iso-value could straddle get fine ranges (the others are skipped whole).
    mSubSlot.assign(mRanges.size(), -1);
    std::int32_t slots = 0;
    for (size_t b = 0; b < mRanges.size(); ++b) {
        if (mRanges[b].min < mRanges[b].max)
            mSubSlot[b] = slots++;
    }
    mSubRanges.resize(size_t(slots) * (SubCount + 1));
    mBricks.resize(size_t(slots) * BrickDim * BrickDim * BrickDim);
    const int ny = mBlockDim.y(), nz = mBlockDim.z();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mRanges.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                          auto acc = mGrid->getConstAccessor();
                          for (size_t b = r.begin(); b != r.end(); ++b) {
                              if (mSubSlot[b] < 0)
                                  continue;
                              const openvdb::Coord origin(
                                  (mBlockMin.x() + int(b / (size_t(ny) * nz))) * (1 << BlockLog2),
                                  (mBlockMin.y() + int((b / nz) % ny)) * (1 << BlockLog2),
                                  (mBlockMin.z() + int(b % nz)) * (1 << BlockLog2));
                              const size_t slot = size_t(mSubSlot[b]);
                              Range* sub = &mSubRanges[slot * (SubCount + 1)];
                              float* brick = &mBricks[slot * BrickDim * BrickDim * BrickDim];
                              loadBlock(acc, origin, BrickDim, brick);
                              subBlockRanges(brick, sub);
                              Range all = sub[0];
                              for (int i = 1; i < SubCount; ++i) {
                                  all.min = std::min(all.min, sub[i].min);
                                  all.max = std::max(all.max, sub[i].max);
                              }
                              sub[SubCount] = all;
                          }
                      });
}

VolumeScene::~VolumeScene() = default;

const openvdb::FloatGrid& VolumeScene::bsplineCoefficients() const {
    std::call_once(mBSplineOnce, [this] { mBSpline = prefilterBSpline(*mGrid); });
    return *mBSpline;
}

namespace {

void include(VolumeScene::Range& r, float v) {
    r.min = std::min(r.min, v);
    r.max = std::max(r.max, v);
}

std::vector<VolumeScene::Range> widenByNeighbours(const std::vector<VolumeScene::Range>& in,
                                                  const openvdb::Coord& dim) {
    const int nx = dim.x(), ny = dim.y(), nz = dim.z();
    auto at = [&](int i, int j, int k) { return (size_t(i) * ny + j) * nz + k; };
    std::vector<VolumeScene::Range> out(in.size());
    tbb::parallel_for(tbb::blocked_range<int>(0, nx), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i != r.end(); ++i)
            for (int j = 0; j < ny; ++j)
                for (int k = 0; k < nz; ++k) {
                    VolumeScene::Range w = in[at(i, j, k)];
                    for (int di = std::max(i - 1, 0); di <= std::min(i + 1, nx - 1); ++di)
                        for (int dj = std::max(j - 1, 0); dj <= std::min(j + 1, ny - 1); ++dj)
                            for (int dk = std::max(k - 1, 0); dk <= std::min(k + 1, nz - 1); ++dk) {
                                const VolumeScene::Range& n = in[at(di, dj, dk)];
                                w.min = std::min(w.min, n.min);
                                w.max = std::max(w.max, n.max);
                            }
                    out[at(i, j, k)] = w;
                }
    });
    return out;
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
                for (int w = 0; w < W; ++w) {
                    const VolumeScene::Range& n = z[(i * N + j * S + w) * M + k];
                    r.min = std::min(r.min, n.min);
                    r.max = std::max(r.max, n.max);
                }
                y[(i * M + j) * M + k] = r;
            }
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < M; ++j)
            for (int k = 0; k < M; ++k) {
                VolumeScene::Range r{FLT_MAX, -FLT_MAX};
                for (int w = 0; w < W; ++w) {
                    const VolumeScene::Range& n = y[((i * S + w) * M + j) * M + k];
                    r.min = std::min(r.min, n.min);
                    r.max = std::max(r.max, n.max);
                }
                if (r.max < r.min)
                    r.max = r.min;
                out[(i * M + j) * M + k] = r;
            }
}

} // namespace

} // namespace scanvdb::render
