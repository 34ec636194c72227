/// @file BSplineCoefficients.cpp
/// @brief The B-spline prefilter, for a whole grid and per super-block on first use.

#include <scanvdb/render/BSplineCoefficients.h>

#include <scanvdb/core/Memory.h>
#include <scanvdb/render/Kernels.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace scanvdb::render {

namespace {

using kernels::kLeafDim;
using kernels::kStrideX;
using kernels::kStrideY;
using Leaf = openvdb::FloatTree::LeafNodeType;

/// One axis of Unser's recursive cubic B-spline prefilter, in place, over @a lanes lines of
/// @a count samples stored side by side (sample k of line q at c[k * lanes + q]), assuming
/// zero beyond both ends (the caller subtracts the background first).
void prefilterLines(double* c, size_t count, int lanes);

/// Leaves beyond the signal's leaves that the coefficients are computed on: the prefilter's
/// response decays as 0.268^k, 4e-10 at two leaves (16 voxels), far below float rounding.
constexpr int kReach = 2;

/// Prefilters every line of voxels along @a axis (0 = x) through @a leaves: each run of leaves
/// adjacent along the axis is one line per cross-section voxel, zero beyond its ends (where
/// the signal is zero to 0.268^16: no signal within kReach leaves).
void prefilterAxis(const std::vector<openvdb::FloatTree::LeafNodeType*>& leaves, int axis);

/// Calls @a visit with the box of each leaf of @a grid and of each tile of another value than
/// the background, within the active box @a active: where the signal (value minus background)
/// may be non-zero. Reads no voxel.
template <typename Visit>
void forEachSignalBox(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& active,
                      Visit&& visit) {
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
        visit(openvdb::CoordBBox(leaf->origin(), leaf->origin().offsetBy(kLeafDim - 1)));
    // Tiles of another value are signal too, voxelised within the active box only (beyond
    // it the renderer never samples).
    auto tile = grid.tree().cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (*tile == grid.background())
            continue;
        openvdb::CoordBBox box = tile.getBoundingBox();
        box.intersect(active);
        if (!box.empty())
            visit(box);
    }
}

/// The signal of the leaf-sized region at @a origin into @a out: the leaf's values, or the
/// tile or background value there, less the background.
void leafSignal(const openvdb::FloatGrid::ConstAccessor& acc, const openvdb::Coord& origin,
                float background, float* out) {
    if (const Leaf* in = acc.probeConstLeaf(origin)) {
        const float* v = in->buffer().data();
        for (openvdb::Index n = 0; n < Leaf::SIZE; ++n)
            out[n] = v[n] - background;
    } else {
        std::fill_n(out, Leaf::SIZE, acc.getValue(origin) - background);
    }
}

/// Leaves per super-block edge.
constexpr int kSuperLeaves = (1 << BSplineCoefficients::SuperLog2) / kLeafDim;

/// The super-blocks (voxel >> SuperLog2) that the leaf-sized box at @a lo .. @a hi, dilated by
/// kReach leaves, overlaps, each passed to @a visit.
template <typename Visit>
void forSupersAround(const openvdb::Coord& lo, const openvdb::Coord& hi, Visit&& visit) {
    constexpr int L = BSplineCoefficients::SuperLog2, Margin = kReach * kLeafDim;
    for (int x = (lo.x() - Margin) >> L; x <= (hi.x() + Margin) >> L; ++x)
        for (int y = (lo.y() - Margin) >> L; y <= (hi.y() + Margin) >> L; ++y)
            for (int z = (lo.z() - Margin) >> L; z <= (hi.z() + Margin) >> L; ++z)
                visit(openvdb::Coord(x, y, z));
}

} // namespace

openvdb::FloatGrid::Ptr prefilterBSpline(const openvdb::FloatGrid& grid) {
    const float background = grid.background();
    auto coeffs = openvdb::FloatGrid::create(background);
    coeffs->setTransform(grid.transform().copy());
    coeffs->setName(grid.getName());
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (grid.empty() || active.empty())
        return coeffs;

    // The signal (value - background) is non-zero only in the grid's leaves and in tiles of
    // another value; the coefficients are computed on those leaves dilated by kReach leaves.
    openvdb::FloatTree& tree = coeffs->tree();
    openvdb::tree::ValueAccessor<openvdb::FloatTree> topology(tree);
    auto touchAround = [&](const openvdb::Coord& origin) {
        for (int i = -kReach; i <= kReach; ++i)
            for (int j = -kReach; j <= kReach; ++j)
                for (int k = -kReach; k <= kReach; ++k)
                    topology.touchLeaf(origin.offsetBy(i * kLeafDim, j * kLeafDim, k * kLeafDim));
    };
    forEachSignalBox(grid, active, [&](const openvdb::CoordBBox& box) {
        for (int x = box.min().x() & ~(kLeafDim - 1); x <= box.max().x(); x += kLeafDim)
            for (int y = box.min().y() & ~(kLeafDim - 1); y <= box.max().y(); y += kLeafDim)
                for (int z = box.min().z() & ~(kLeafDim - 1); z <= box.max().z(); z += kLeafDim)
                    touchAround(openvdb::Coord(x, y, z));
    });

    std::vector<Leaf*> leaves;
    leaves.reserve(tree.leafCount());
    for (auto leaf = tree.beginLeaf(); leaf; ++leaf)
        leaves.push_back(&*leaf);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, leaves.size()), [&](const tbb::blocked_range<size_t>& r) {
            auto acc = grid.getConstAccessor();
            for (size_t i = r.begin(); i != r.end(); ++i) {
                leafSignal(acc, leaves[i]->origin(), background, leaves[i]->buffer().data());
            }
        });
    for (int axis : {2, 1, 0})
        prefilterAxis(leaves, axis);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size()),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                              float* out = leaves[i]->buffer().data();
                              for (openvdb::Index n = 0; n < Leaf::SIZE; ++n)
                                  out[n] += background;
                              leaves[i]->setValuesOn();
                          }
                      });
    return coeffs;
}

/// The coefficients of one super-block: for each of its leaves (x slowest, z fastest) a slot
/// in @a values, or -1 where the leaf holds only the background.
struct BSplineCoefficients::Block {
    std::vector<std::int32_t> slot;
    std::vector<float> values;
};

struct BSplineCoefficients::Super {
    openvdb::Coord origin;
    tbb::collaborative_once_flag once;
    std::unique_ptr<Block> block;
    std::atomic<const Block*> ready{nullptr};
};

BSplineCoefficients::BSplineCoefficients(const openvdb::FloatGrid& grid)
    : mGrid(&grid), mBackground(grid.background()), mActive(grid.evalActiveVoxelBoundingBox()) {
    if (grid.empty() || mActive.empty())
        return;
    // The super-blocks that hold a leaf of prefilterBSpline()'s coefficients: those within
    // kReach leaves of a leaf of the grid or of a tile of another value (within the active
    // box). Only the leaf origins and the tiles are read, no voxel.
    // Each super-block of the index costs its entry and its slot, built or not: a small file
    // of large tiles of another value would ask for more than the machine has (a solid cube
    // of 40960^3 voxels in 17 KB of tiles, 2 billion super-blocks). Counted with overlaps, so
    // an upper bound; refused before anything is allocated.
    auto supersAround = [](const openvdb::CoordBBox& box) {
        constexpr int L = SuperLog2, Margin = kReach * kLeafDim;
        double n = 1.0;
        for (int a = 0; a < 3; ++a)
            n *= double(((box.max()[a] + Margin) >> L) - ((box.min()[a] - Margin) >> L) + 1);
        return n;
    };
    double supers = 0.0;
    forEachSignalBox(grid, mActive,
                     [&](const openvdb::CoordBBox& box) { supers += supersAround(box); });
    // No more than the super-blocks around the active box, however the boxes overlap.
    supers = std::min(supers, supersAround(mActive));
    constexpr double kBytesPerSuper = sizeof(Super) + 4.0 * sizeof(void*) + sizeof(openvdb::Coord);
    core::requireMemory(supers * kBytesPerSuper,
                        "the B-spline coefficients' index of the grid's tiles", grid.getName());
    std::vector<openvdb::Coord> origins;
    auto note = [&](const openvdb::Coord& s) {
        if (mIndex.emplace(s, origins.size()).second)
            origins.push_back(s);
    };
    forEachSignalBox(grid, mActive, [&](const openvdb::CoordBBox& box) {
        forSupersAround(box.min(), box.max(), note);
    });
    mCount = origins.size();
    mSupers = std::make_unique<Super[]>(mCount);
    for (std::size_t i = 0; i < mCount; ++i)
        mSupers[i].origin = origins[i];
}

BSplineCoefficients::~BSplineCoefficients() = default;

const float* BSplineCoefficients::leaf(const openvdb::Coord& ijk) const {
    constexpr int L = SuperLog2, M = kSuperLeaves - 1;
    const auto found = mIndex.find(openvdb::Coord(ijk.x() >> L, ijk.y() >> L, ijk.z() >> L));
    if (found == mIndex.end())
        return nullptr;
    const Block* b = block(mSupers[found->second]);
    const int lx = (ijk.x() >> 3) & M, ly = (ijk.y() >> 3) & M, lz = (ijk.z() >> 3) & M;
    const std::int32_t slot = b->slot[size_t((lx * kSuperLeaves + ly) * kSuperLeaves + lz)];
    return slot < 0 ? nullptr : &b->values[size_t(slot) * Leaf::SIZE];
}

const BSplineCoefficients::Block* BSplineCoefficients::block(Super& s) const {
    if (const Block* b = s.ready.load(std::memory_order_acquire))
        return b;
    tbb::collaborative_call_once(s.once, [&] { build(s); });
    return s.ready.load(std::memory_order_acquire);
}

void BSplineCoefficients::buildAll() const {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mCount),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              block(mSupers[i]);
                      });
}

void BSplineCoefficients::build(Super& s) const {
    // prefilterBSpline() on a window of the grid: the super-block and kReach leaves around it,
    // whose coefficient leaves are those within kReach leaves of a signal leaf, so the signal
    // is looked at kReach leaves further out. Leaf slots are indexed from the window's corner.
    constexpr int S = kSuperLeaves, W = S + 2 * kReach, G = W + 2 * kReach;
    const openvdb::Coord superOrigin(s.origin.x() * (1 << SuperLog2),
                                     s.origin.y() * (1 << SuperLog2),
                                     s.origin.z() * (1 << SuperLog2));
    auto slotOrigin = [&](int i, int j, int k, int margin) {
        return superOrigin.offsetBy((i - margin) * kLeafDim, (j - margin) * kLeafDim,
                                    (k - margin) * kLeafDim);
    };
    auto acc = mGrid->getConstAccessor();
    // Signal slots over the window widened by kReach: a leaf of the grid, or a tile of another
    // value than the background within the active box (as prefilterBSpline() voxelises it).
    std::vector<char> signal(size_t(G) * G * G, 0);
    for (int i = 0; i < G; ++i)
        for (int j = 0; j < G; ++j)
            for (int k = 0; k < G; ++k) {
                const openvdb::Coord o = slotOrigin(i, j, k, 2 * kReach);
                bool on = acc.probeConstLeaf(o) != nullptr;
                if (!on && acc.getValue(o) != mBackground)
                    on = mActive.hasOverlap(openvdb::CoordBBox(o, o.offsetBy(kLeafDim - 1)));
                signal[(size_t(i) * G + j) * G + k] = on;
            }
    // Coefficient leaves of the window: signal dilated by kReach slots (a cube), separably.
    auto dilate = [](const std::vector<char>& in, int n, int stride) {
        std::vector<char> out(in.size(), 0);
        for (size_t at = 0; at < in.size(); ++at) {
            const int pos = int(at / size_t(stride)) % n;
            char v = 0;
            for (int d = -kReach; d <= kReach && !v; ++d)
                if (pos + d >= 0 && pos + d < n)
                    v = in[size_t(std::ptrdiff_t(at) + std::ptrdiff_t(d) * stride)];
            out[at] = v;
        }
        return out;
    };
    std::vector<char> grown = dilate(dilate(dilate(signal, G, 1), G, G), G, G * G);
    std::vector<std::unique_ptr<Leaf>> owned;
    std::vector<Leaf*> leaves;
    std::vector<int> windowSlot; // of each leaf, i * W * W + j * W + k
    for (int i = 0; i < W; ++i)
        for (int j = 0; j < W; ++j)
            for (int k = 0; k < W; ++k) {
                if (!grown[(size_t(i + kReach) * G + j + kReach) * G + k + kReach])
                    continue;
                const openvdb::Coord o = slotOrigin(i, j, k, kReach);
                owned.push_back(std::make_unique<Leaf>(o, 0.f));
                leafSignal(acc, o, mBackground, owned.back()->buffer().data());
                leaves.push_back(owned.back().get());
                windowSlot.push_back((i * W + j) * W + k);
            }
    // Each pass filters only the lines that the passes after it read: the last (along x) the
    // rows through the super-block itself, the one along y the rows at the super-block's z
    // (across the whole window in x, which the x pass reads), the first (along z) every row.
    // A line's recursion reads its own samples only, so the coefficients kept are the very
    // numbers that filtering the whole window in every pass gives, for about 0.6 of the work.
    auto inCore = [](int slot) { return slot >= kReach && slot < kReach + S; };
    std::vector<Leaf*> alongY, alongX;
    for (size_t n = 0; n < leaves.size(); ++n) {
        const int w = windowSlot[n], j = (w / W) % W, k = w % W;
        if (!inCore(k))
            continue;
        alongY.push_back(leaves[n]);
        if (inCore(j))
            alongX.push_back(leaves[n]);
    }
    prefilterAxis(leaves, 2);
    prefilterAxis(alongY, 1);
    prefilterAxis(alongX, 0);
    // Keep the super-block's own leaves.
    auto inside = [&](int w, int* local) {
        const int i = w / (W * W) - kReach, j = (w / W) % W - kReach, k = w % W - kReach;
        *local = (i * S + j) * S + k;
        return i >= 0 && j >= 0 && k >= 0 && i < S && j < S && k < S;
    };
    int local = 0;
    size_t kept = 0;
    for (int w : windowSlot)
        kept += inside(w, &local);
    auto block = std::make_unique<Block>();
    block->slot.assign(size_t(S) * S * S, -1);
    block->values.resize(kept * Leaf::SIZE);
    std::int32_t next = 0;
    for (size_t n = 0; n < leaves.size(); ++n) {
        if (!inside(windowSlot[n], &local))
            continue;
        block->slot[size_t(local)] = next;
        const float* c = leaves[n]->buffer().data();
        float* out = &block->values[size_t(next++) * Leaf::SIZE];
        for (openvdb::Index v = 0; v < Leaf::SIZE; ++v)
            out[v] = c[v] + mBackground;
    }
    mBytes.fetch_add(block->slot.size() * sizeof(std::int32_t) +
                         block->values.size() * sizeof(float),
                     std::memory_order_relaxed);
    mBuilt.fetch_add(1, std::memory_order_relaxed);
    s.block = std::move(block);
    s.ready.store(s.block.get(), std::memory_order_release);
}

namespace {

void prefilterLines(double* c, size_t count, int lanes) {
    const double z = std::sqrt(3.0) - 2.0;
    // Causal pass c+[k] = 6 s[k] + z c+[k-1], anti-causal c[k] = z (c[k+1] - c+[k]), in
    // place, zero outside the line (kReach leaves of margin make that exact to ~z^16).
    for (int q = 0; q < lanes; ++q)
        c[q] *= 6.0;
    for (size_t k = 1; k < count; ++k) {
        double* row = c + k * size_t(lanes);
        const double* prev = row - lanes;
        for (int q = 0; q < lanes; ++q)
            row[q] = 6.0 * row[q] + z * prev[q];
    }
    double* last = c + (count - 1) * size_t(lanes);
    for (int q = 0; q < lanes; ++q)
        last[q] = -z * last[q];
    for (size_t k = count - 1; k-- > 0;) {
        double* row = c + k * size_t(lanes);
        const double* next = row + lanes;
        for (int q = 0; q < lanes; ++q)
            row[q] = z * (next[q] - row[q]);
    }
}

void prefilterAxis(const std::vector<openvdb::FloatTree::LeafNodeType*>& leaves, int axis) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2; // the cross-section's axes
    // Runs: leaves sorted by their cross-section position, then along the axis.
    std::vector<Leaf*> sorted(leaves);
    std::sort(sorted.begin(), sorted.end(), [&](const Leaf* a, const Leaf* b) {
        const openvdb::Coord &p = a->origin(), &q = b->origin();
        if (p[u] != q[u])
            return p[u] < q[u];
        if (p[v] != q[v])
            return p[v] < q[v];
        return p[axis] < q[axis];
    });
    std::vector<std::pair<size_t, size_t>> runs; // [first, last) in sorted
    for (size_t i = 0; i < sorted.size();) {
        size_t j = i + 1;
        while (j < sorted.size() && sorted[j]->origin()[u] == sorted[i]->origin()[u] &&
               sorted[j]->origin()[v] == sorted[i]->origin()[v] &&
               sorted[j]->origin()[axis] == sorted[j - 1]->origin()[axis] + kLeafDim) {
            ++j;
        }
        runs.emplace_back(i, j);
        i = j;
    }
    const int stride = axis == 0 ? kStrideX : axis == 1 ? kStrideY : 1;
    // The 64 lines of a run side by side: buffer[t][lane], lane = the cross-section voxel,
    // so each step of the recursion is one loop over 64 independent lanes (vectorised).
    constexpr int Lanes = kLeafDim * kLeafDim;
    int laneBase[Lanes];
    for (int a = 0; a < kLeafDim; ++a)
        for (int b = 0; b < kLeafDim; ++b) {
            openvdb::Coord local(0);
            local[u] = a;
            local[v] = b;
            laneBase[a * kLeafDim + b] = int(Leaf::coordToOffset(local));
        }
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, runs.size()), [&](const tbb::blocked_range<size_t>& r) {
            std::vector<double> buffer;
            for (size_t n = r.begin(); n != r.end(); ++n) {
                const auto [first, last] = runs[n];
                const size_t count = (last - first) * kLeafDim;
                buffer.resize(count * Lanes);
                for (size_t l = first; l < last; ++l) {
                    const float* d = sorted[l]->buffer().data();
                    for (int k = 0; k < kLeafDim; ++k) {
                        double* row = &buffer[((l - first) * kLeafDim + k) * Lanes];
                        for (int q = 0; q < Lanes; ++q)
                            row[q] = d[laneBase[q] + k * stride];
                    }
                }
                prefilterLines(buffer.data(), count, Lanes);
                for (size_t l = first; l < last; ++l) {
                    float* d = sorted[l]->buffer().data();
                    for (int k = 0; k < kLeafDim; ++k) {
                        const double* row = &buffer[((l - first) * kLeafDim + k) * Lanes];
                        for (int q = 0; q < Lanes; ++q)
                            d[laneBase[q] + k * stride] = float(row[q]);
                    }
                }
            }
        });
}

} // namespace

} // namespace scanvdb::render
