/// @file Filter.cpp
/// @brief Trilinear, Catmull-Rom and cubic B-spline reconstruction, their analytic gradients,
/// and the B-spline prefilter.

#include <scanvdb/render/Filter.h>

#include <scanvdb/render/Kernels.h>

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

/// One axis of Unser's recursive cubic B-spline prefilter over @a count samples spaced by
/// @a stride, assuming zero beyond both ends (the caller subtracts the background first).
void prefilterLine(float* data, size_t count, size_t stride);

/// Shared body of sampleValue() and sampleGradient().
double evaluate(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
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
    double wx[4], wy[4], wz[4], dw[4];
    auto weights = kind == FilterKind::CatmullRom ? catmullRomWeights : bsplineWeights;
    weights(t.x(), wx, dw);
    weights(t.y(), wy, dw);
    weights(t.z(), wz, dw);
    return float(tensorProduct(block, 4, wx, wy, wz, nullptr, nullptr, nullptr, nullptr));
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
    const float background = grid.background();
    auto coeffs = openvdb::FloatGrid::create(background);
    coeffs->setTransform(grid.transform().copy());
    coeffs->setName(grid.getName());
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (grid.empty() || active.empty())
        return coeffs;

    constexpr int margin = 12;
    const openvdb::CoordBBox box(active.min().offsetBy(-margin), active.max().offsetBy(margin));
    const openvdb::Coord dim = box.dim();
    const size_t nx = size_t(dim.x()), ny = size_t(dim.y()), nz = size_t(dim.z());
    std::vector<float> data(nx * ny * nz);
    auto index = [&](size_t i, size_t j, size_t k) { return (i * ny + j) * nz + k; };

    auto acc = grid.getConstAccessor();
    for (size_t i = 0; i < nx; ++i) {
        for (size_t j = 0; j < ny; ++j) {
            for (size_t k = 0; k < nz; ++k) {
                const openvdb::Coord ijk = box.min() + openvdb::Coord(int(i), int(j), int(k));
                data[index(i, j, k)] = acc.getValue(ijk) - background;
            }
        }
    }
    for (size_t i = 0; i < nx; ++i)
        for (size_t j = 0; j < ny; ++j)
            prefilterLine(&data[index(i, j, 0)], nz, 1);
    for (size_t i = 0; i < nx; ++i)
        for (size_t k = 0; k < nz; ++k)
            prefilterLine(&data[index(i, 0, k)], ny, nz);
    for (size_t j = 0; j < ny; ++j)
        for (size_t k = 0; k < nz; ++k)
            prefilterLine(&data[index(0, j, k)], nx, ny * nz);

    auto out = coeffs->getAccessor();
    for (size_t i = 0; i < nx; ++i) {
        for (size_t j = 0; j < ny; ++j) {
            for (size_t k = 0; k < nz; ++k) {
                const openvdb::Coord ijk = box.min() + openvdb::Coord(int(i), int(j), int(k));
                out.setValueOn(ijk, data[index(i, j, k)] + background);
            }
        }
    }
    return coeffs;
}

namespace {

void prefilterLine(float* data, size_t count, size_t stride) {
    const double z = std::sqrt(3.0) - 2.0;
    // Causal pass c+[k] = 6 s[k] + z c+[k-1], anti-causal c[k] = z (c[k+1] - c+[k]), zero
    // outside the line (the margin makes that exact to ~z^12).
    std::vector<double> c(count);
    double prev = 0.0;
    for (size_t k = 0; k < count; ++k) {
        prev = 6.0 * double(data[k * stride]) + z * prev;
        c[k] = prev;
    }
    double next = 0.0;
    for (size_t k = count; k-- > 0;) {
        next = z * (next - c[k]);
        data[k * stride] = float(next);
    }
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
        return tensorProduct(block, 2, wx, wy, wz, d, d, d, grad);
    }
    float block[64];
    loadBlock(acc, cell.offsetBy(-1), 4, block);
    double wx[4], wy[4], wz[4], dwx[4], dwy[4], dwz[4];
    auto weights = kind == FilterKind::CatmullRom ? catmullRomWeights : bsplineWeights;
    weights(t.x(), wx, dwx);
    weights(t.y(), wy, dwy);
    weights(t.z(), wz, dwz);
    return tensorProduct(block, 4, wx, wy, wz, dwx, dwy, dwz, grad);
}

} // namespace

} // namespace scanvdb::render
