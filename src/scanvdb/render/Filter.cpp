/// @file Filter.cpp
/// @brief Trilinear, Catmull-Rom and cubic B-spline reconstruction, their analytic gradients,
/// and the B-spline prefilter.

#include <scanvdb/render/Filter.h>

#include <scanvdb/render/Kernels.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace scanvdb::render {

namespace {

using kernels::bsplineWeights;
using kernels::catmullRomWeights;
using kernels::kLeafDim;
using kernels::kStrideX;
using kernels::kStrideY;
using kernels::tensorProduct;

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

/// Shared body of sampleValue() and sampleGradient().
double evaluate(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
                openvdb::Vec3d* grad);

/// The weights (and derivative weights, when @a dw is given) of cubic filter @a kind along
/// one axis: the one place that picks Catmull-Rom or B-spline weights.
inline void cubicWeights(FilterKind kind, double t, double w[4], double dw[4] = nullptr) {
    if (kind == FilterKind::CatmullRom) {
        catmullRomWeights(t, w, dw);
    } else {
        bsplineWeights(t, w, dw);
    }
}

/// A cubic's value and its gradient into @a grad, from the cell's 4^3 block.
double cubicBlockGradient(FilterKind kind, const float* block, const openvdb::Vec3d& t,
                          openvdb::Vec3d* grad);

} // namespace

int filterApron(FilterKind kind) {
    return kind == FilterKind::Linear ? 1 : 2;
}

void loadBlock(const FloatAccessor& acc, const openvdb::Coord& base, int n, float* out) {
    using kernels::inLeaf;
    if (inLeaf(base.x()) + n <= kLeafDim && inLeaf(base.y()) + n <= kLeafDim &&
        inLeaf(base.z()) + n <= kLeafDim) {
        if (const auto* leaf = acc.probeConstLeaf(base)) {
            const float* corner = leaf->buffer().data() + kernels::leafOffset(base);
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) {
                    const float* row = corner + i * kStrideX + j * kStrideY;
                    for (int k = 0; k < n; ++k)
                        *out++ = row[k];
                }
            }
            return;
        }
    }
    // Piece by piece, one per 8^3 leaf region the block overlaps: one probe per piece, and a
    // region without a leaf is one tile or background value throughout.
    for (int x0 = 0; x0 < n;) {
        const int px = base.x() + x0, nx = std::min(n - x0, kLeafDim - inLeaf(px));
        for (int y0 = 0; y0 < n;) {
            const int py = base.y() + y0, ny = std::min(n - y0, kLeafDim - inLeaf(py));
            for (int z0 = 0; z0 < n;) {
                const int pz = base.z() + z0, nz = std::min(n - z0, kLeafDim - inLeaf(pz));
                const openvdb::Coord corner(px, py, pz);
                if (const auto* leaf = acc.probeConstLeaf(corner)) {
                    const float* first = leaf->buffer().data() + kernels::leafOffset(corner);
                    for (int i = 0; i < nx; ++i)
                        for (int j = 0; j < ny; ++j) {
                            const float* row = first + i * kStrideX + j * kStrideY;
                            float* dst = out + ((x0 + i) * n + y0 + j) * n + z0;
                            for (int k = 0; k < nz; ++k)
                                dst[k] = row[k];
                        }
                } else {
                    const float v = acc.getValue(corner);
                    for (int i = 0; i < nx; ++i)
                        for (int j = 0; j < ny; ++j) {
                            float* dst = out + ((x0 + i) * n + y0 + j) * n + z0;
                            for (int k = 0; k < nz; ++k)
                                dst[k] = v;
                        }
                }
                z0 += nz;
            }
            y0 += ny;
        }
        x0 += nx;
    }
}

float sampleValue(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p) {
    return float(evaluate(kind, acc, p, nullptr));
}

float sampleBlock(FilterKind kind, const float* block, const openvdb::Vec3d& t) {
    if (kind == FilterKind::Linear)
        return float(kernels::trilinear(block, t.x(), t.y(), t.z()));
    double wx[4], wy[4], wz[4];
    cubicWeights(kind, t.x(), wx);
    cubicWeights(kind, t.y(), wy);
    cubicWeights(kind, t.z(), wz);
    return float(kernels::tensorValue<4>(block, wx, wy, wz));
}

openvdb::Vec3d sampleBlockGradient(FilterKind kind, const float* block, const openvdb::Vec3d& t) {
    openvdb::Vec3d grad;
    if (kind == FilterKind::Linear) {
        const double wx[2] = {1.0 - t.x(), t.x()}, wy[2] = {1.0 - t.y(), t.y()},
                     wz[2] = {1.0 - t.z(), t.z()}, d[2] = {-1.0, 1.0};
        tensorProduct<2, true>(block, wx, wy, wz, d, d, d, &grad);
    } else {
        cubicBlockGradient(kind, block, t, &grad);
    }
    return grad;
}

openvdb::Vec3d sampleGradient(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
                              float* value) {
    openvdb::Vec3d grad;
    const double v = evaluate(kind, acc, p, &grad);
    if (value)
        *value = float(v);
    return grad;
}

openvdb::FloatGrid::Ptr prefilterBSpline(const openvdb::FloatGrid& grid) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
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
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
        touchAround(leaf->origin());
    // Tiles of another value are signal too, voxelised within the active box only (beyond
    // it the renderer never samples).
    auto tile = grid.tree().cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (*tile == background)
            continue;
        openvdb::CoordBBox box = tile.getBoundingBox();
        box.intersect(active);
        if (box.empty())
            continue;
        for (int x = box.min().x() & ~(kLeafDim - 1); x <= box.max().x(); x += kLeafDim)
            for (int y = box.min().y() & ~(kLeafDim - 1); y <= box.max().y(); y += kLeafDim)
                for (int z = box.min().z() & ~(kLeafDim - 1); z <= box.max().z(); z += kLeafDim)
                    touchAround(openvdb::Coord(x, y, z));
    }

    std::vector<Leaf*> leaves;
    leaves.reserve(tree.leafCount());
    for (auto leaf = tree.beginLeaf(); leaf; ++leaf)
        leaves.push_back(&*leaf);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, leaves.size()), [&](const tbb::blocked_range<size_t>& r) {
            auto acc = grid.getConstAccessor();
            for (size_t i = r.begin(); i != r.end(); ++i) {
                Leaf& leaf = *leaves[i];
                float* out = leaf.buffer().data();
                if (const Leaf* in = acc.probeConstLeaf(leaf.origin())) {
                    const float* v = in->buffer().data();
                    for (openvdb::Index n = 0; n < Leaf::SIZE; ++n)
                        out[n] = v[n] - background;
                } else {
                    std::fill_n(out, Leaf::SIZE, acc.getValue(leaf.origin()) - background);
                }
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

double evaluate(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
                openvdb::Vec3d* grad) {
    const openvdb::Vec3d fl(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
    const openvdb::Vec3d t = p - fl;
    const openvdb::Coord cell(int(fl.x()), int(fl.y()), int(fl.z()));
    if (kind == FilterKind::Linear) {
        float block[8];
        loadBlock(acc, cell, 2, block);
        if (!grad)
            return kernels::trilinear(block, t.x(), t.y(), t.z());
        const double wx[2] = {1.0 - t.x(), t.x()}, wy[2] = {1.0 - t.y(), t.y()},
                     wz[2] = {1.0 - t.z(), t.z()}, d[2] = {-1.0, 1.0};
        return tensorProduct<2, true>(block, wx, wy, wz, d, d, d, grad);
    }
    float block[64];
    loadBlock(acc, cell.offsetBy(-1), 4, block);
    if (!grad)
        return sampleBlock(kind, block, t);
    return cubicBlockGradient(kind, block, t, grad);
}

double cubicBlockGradient(FilterKind kind, const float* block, const openvdb::Vec3d& t,
                          openvdb::Vec3d* grad) {
    double wx[4], wy[4], wz[4], dwx[4], dwy[4], dwz[4];
    cubicWeights(kind, t.x(), wx, dwx);
    cubicWeights(kind, t.y(), wy, dwy);
    cubicWeights(kind, t.z(), wz, dwz);
    return tensorProduct<4, true>(block, wx, wy, wz, dwx, dwy, dwz, grad);
}

} // namespace

} // namespace scanvdb::render
