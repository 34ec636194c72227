/// @file Filter.cpp
/// @brief Trilinear, Catmull-Rom and cubic B-spline (prefiltered or smoothing) reconstruction,
/// their analytic gradients, and the block loads they read (from a grid or from B-spline
/// coefficients).

#include <scanvdb/render/Filter.h>

#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Kernels.h>

#include <algorithm>
#include <cmath>

namespace scanvdb::render {

namespace {

using kernels::bsplineWeights;
using kernels::catmullRomWeights;
using kernels::kLeafDim;
using kernels::kStrideX;
using kernels::kStrideY;
using kernels::tensorProduct;

/// The values of the leaf holding @a ijk, or nullptr where there is no leaf; for the two
/// kinds of accessor the filters read through.
inline const float* leafValues(const FloatAccessor& acc, const openvdb::Coord& ijk) {
    const auto* leaf = acc.probeConstLeaf(ijk);
    return leaf ? leaf->buffer().data() : nullptr;
}
inline const float* leafValues(const CoefficientAccessor& acc, const openvdb::Coord& ijk) {
    return acc.probeLeaf(ijk);
}

/// Body of both loadBlock()s.
template <typename Accessor>
void loadBlockFrom(const Accessor& acc, const openvdb::Coord& base, int n, float* out);

/// Shared body of sampleValue() and sampleGradient(), for both kinds of accessor.
template <typename Accessor>
double evaluate(FilterKind kind, const Accessor& acc, const openvdb::Vec3d& p,
                openvdb::Vec3d* grad);

/// The weights (and derivative weights, when @a dw is given) of cubic filter @a kind along
/// one axis: the one place that picks Catmull-Rom or B-spline weights (BSpline and Smooth share
/// the B-spline's; they differ in what they weigh, coefficients or voxels).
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
    loadBlockFrom(acc, base, n, out);
}

void loadBlock(const CoefficientAccessor& acc, const openvdb::Coord& base, int n, float* out) {
    loadBlockFrom(acc, base, n, out);
}

float sampleValue(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p) {
    return float(evaluate(kind, acc, p, nullptr));
}

float sampleValue(const CoefficientAccessor& acc, const openvdb::Vec3d& p) {
    return float(evaluate(FilterKind::BSpline, acc, p, nullptr));
}

double sampleBlock(FilterKind kind, const float* block, const openvdb::Vec3d& t) {
    if (kind == FilterKind::Linear)
        return kernels::trilinear(block, t.x(), t.y(), t.z());
    double wx[4], wy[4], wz[4];
    cubicWeights(kind, t.x(), wx);
    cubicWeights(kind, t.y(), wy);
    cubicWeights(kind, t.z(), wz);
    return kernels::tensorValue<4>(block, wx, wy, wz);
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

openvdb::Vec3d sampleGradient(const CoefficientAccessor& acc, const openvdb::Vec3d& p,
                              float* value) {
    openvdb::Vec3d grad;
    const double v = evaluate(FilterKind::BSpline, acc, p, &grad);
    if (value)
        *value = float(v);
    return grad;
}

namespace {

template <typename Accessor>
void loadBlockFrom(const Accessor& acc, const openvdb::Coord& base, int n, float* out) {
    using kernels::inLeaf;
    if (inLeaf(base.x()) + n <= kLeafDim && inLeaf(base.y()) + n <= kLeafDim &&
        inLeaf(base.z()) + n <= kLeafDim) {
        if (const float* values = leafValues(acc, base)) {
            const float* corner = values + kernels::leafOffset(base);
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
                if (const float* values = leafValues(acc, corner)) {
                    const float* first = values + kernels::leafOffset(corner);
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

template <typename Accessor>
double evaluate(FilterKind kind, const Accessor& acc, const openvdb::Vec3d& p,
                openvdb::Vec3d* grad) {
    openvdb::Vec3d t;
    const openvdb::Coord cell = kernels::cellOf(p, t);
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
