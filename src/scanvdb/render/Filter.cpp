/// @file Filter.cpp
/// @brief Trilinear, Catmull-Rom and cubic B-spline reconstruction, their analytic gradients,
/// and the B-spline prefilter.

#include "scanvdb/render/Filter.h"

#include "scanvdb/core/Error.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace scanvdb::render {

namespace {

/// Cubic weights of the four samples at offsets -1, 0, 1, 2 around fraction @a t, and their
/// derivatives with respect to t.
void catmullRomWeights(double t, double w[4], double dw[4]);
void bsplineWeights(double t, double w[4], double dw[4]);

/// Tensor-product evaluation of an n^3 block (n = 2 or 4) with per-axis weights; returns the
/// value and, if @a grad is given, the gradient from the derivative weights.
double tensorProduct(const float* block, int n, const double* wx, const double* wy,
                     const double* wz, const double* dwx, const double* dwy, const double* dwz,
                     openvdb::Vec3d* grad);

/// One axis of Unser's recursive cubic B-spline prefilter over @a count samples spaced by
/// @a stride, assuming zero beyond both ends (the caller subtracts the background first).
void prefilterLine(float* data, size_t count, size_t stride);

/// Shared body of sampleValue() and sampleGradient().
double evaluate(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p,
                openvdb::Vec3d* grad);

} // namespace

int
filterApron(FilterKind kind)
{
    return kind == FilterKind::Linear ? 1 : 2;
}

void
loadBlock(const FloatAccessor& acc, const openvdb::Coord& base, int n, float* out)
{
    const int lx = base.x() & 7, ly = base.y() & 7, lz = base.z() & 7;
    if (lx + n <= 8 && ly + n <= 8 && lz + n <= 8) {
        if (const auto* leaf = acc.probeConstLeaf(base)) {
            const float* data = leaf->buffer().data();
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) {
                    const float* row = data + ((lx + i) << 6) + ((ly + j) << 3) + lz;
                    for (int k = 0; k < n; ++k) *out++ = row[k];
                }
            }
            return;
        }
    }
    // Piece by piece, one per 8^3 leaf region the block overlaps: one probe per piece, and a
    // region without a leaf is one tile or background value throughout.
    for (int x0 = 0; x0 < n;) {
        const int px = base.x() + x0, nx = std::min(n - x0, 8 - (px & 7));
        for (int y0 = 0; y0 < n;) {
            const int py = base.y() + y0, ny = std::min(n - y0, 8 - (py & 7));
            for (int z0 = 0; z0 < n;) {
                const int pz = base.z() + z0, nz = std::min(n - z0, 8 - (pz & 7));
                const openvdb::Coord corner(px, py, pz);
                if (const auto* leaf = acc.probeConstLeaf(corner)) {
                    const float* data = leaf->buffer().data();
                    for (int i = 0; i < nx; ++i)
                        for (int j = 0; j < ny; ++j) {
                            const float* row =
                                data + (((px & 7) + i) << 6) + (((py & 7) + j) << 3) + (pz & 7);
                            float* dst = out + ((x0 + i) * n + y0 + j) * n + z0;
                            for (int k = 0; k < nz; ++k) dst[k] = row[k];
                        }
                } else {
                    const float v = acc.getValue(corner);
                    for (int i = 0; i < nx; ++i)
                        for (int j = 0; j < ny; ++j) {
                            float* dst = out + ((x0 + i) * n + y0 + j) * n + z0;
                            for (int k = 0; k < nz; ++k) dst[k] = v;
                        }
                }
                z0 += nz;
            }
            y0 += ny;
        }
        x0 += nx;
    }
}

float
sampleValue(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p)
{
    return float(evaluate(kind, acc, p, nullptr));
}

float
sampleBlock(FilterKind kind, const float* block, const openvdb::Vec3d& t)
{
    if (kind == FilterKind::Linear) {
        const double wx[2] = {1.0 - t.x(), t.x()}, wy[2] = {1.0 - t.y(), t.y()},
                     wz[2] = {1.0 - t.z(), t.z()};
        return float(tensorProduct(block, 2, wx, wy, wz, nullptr, nullptr, nullptr, nullptr));
    }
    double wx[4], wy[4], wz[4], dw[4];
    auto weights = kind == FilterKind::CatmullRom ? catmullRomWeights : bsplineWeights;
    weights(t.x(), wx, dw);
    weights(t.y(), wy, dw);
    weights(t.z(), wz, dw);
    return float(tensorProduct(block, 4, wx, wy, wz, nullptr, nullptr, nullptr, nullptr));
}

openvdb::Vec3d
sampleGradient(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p, float* value)
{
    openvdb::Vec3d grad;
    const double v = evaluate(kind, acc, p, &grad);
    if (value) *value = float(v);
    return grad;
}

openvdb::FloatGrid::Ptr
prefilterBSpline(const openvdb::FloatGrid& grid)
{
    const float background = grid.background();
    auto coeffs = openvdb::FloatGrid::create(background);
    coeffs->setTransform(grid.transform().copy());
    coeffs->setName(grid.getName());
    const openvdb::CoordBBox active = grid.evalActiveVoxelBoundingBox();
    if (grid.empty() || active.empty()) return coeffs;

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
                const float v = acc.getValue(ijk);
                data[index(i, j, k)] = std::isfinite(v) ? v - background : 0.f;
            }
        }
    }
    for (size_t i = 0; i < nx; ++i)
        for (size_t j = 0; j < ny; ++j) prefilterLine(&data[index(i, j, 0)], nz, 1);
    for (size_t i = 0; i < nx; ++i)
        for (size_t k = 0; k < nz; ++k) prefilterLine(&data[index(i, 0, k)], ny, nz);
    for (size_t j = 0; j < ny; ++j)
        for (size_t k = 0; k < nz; ++k) prefilterLine(&data[index(0, j, k)], nx, ny * nz);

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

void
catmullRomWeights(double t, double w[4], double dw[4])
{
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
    w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
    dw[0] = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0);
    dw[1] = 0.5 * (9.0 * t2 - 10.0 * t);
    dw[2] = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0);
    dw[3] = 0.5 * (3.0 * t2 - 2.0 * t);
}

void
bsplineWeights(double t, double w[4], double dw[4])
{
    const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
    w[0] = s * s * s / 6.0;
    w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
    w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
    w[3] = t3 / 6.0;
    dw[0] = -0.5 * s * s;
    dw[1] = 1.5 * t2 - 2.0 * t;
    dw[2] = -1.5 * t2 + t + 0.5;
    dw[3] = 0.5 * t2;
}

double
tensorProduct(const float* block, int n, const double* wx, const double* wy, const double* wz,
              const double* dwx, const double* dwy, const double* dwz, openvdb::Vec3d* grad)
{
    double value = 0.0, gx = 0.0, gy = 0.0, gz = 0.0;
    for (int i = 0; i < n; ++i) {
        double sv = 0.0, sdz = 0.0, sdy = 0.0;
        for (int j = 0; j < n; ++j) {
            const float* row = block + (i * n + j) * n;
            double r = 0.0, rd = 0.0;
            for (int k = 0; k < n; ++k) {
                r += wz[k] * row[k];
                if (grad) rd += dwz[k] * row[k];
            }
            sv += wy[j] * r;
            if (grad) {
                sdy += dwy[j] * r;
                sdz += wy[j] * rd;
            }
        }
        value += wx[i] * sv;
        if (grad) {
            gx += dwx[i] * sv;
            gy += wx[i] * sdy;
            gz += wx[i] * sdz;
        }
    }
    if (grad) *grad = openvdb::Vec3d(gx, gy, gz);
    return value;
}

void
prefilterLine(float* data, size_t count, size_t stride)
{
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

double
evaluate(FilterKind kind, const FloatAccessor& acc, const openvdb::Vec3d& p, openvdb::Vec3d* grad)
{
    const openvdb::Vec3d fl(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
    const openvdb::Vec3d t = p - fl;
    const openvdb::Coord cell(int(fl.x()), int(fl.y()), int(fl.z()));
    if (kind == FilterKind::Linear) {
        float block[8];
        loadBlock(acc, cell, 2, block);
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
