#pragma once

/// @file Kernels.h
/// @brief The arithmetic every reconstruction shares: per-axis filter weights, the tensor
/// product over a block of voxels, the trilinear lerp, and the leaf buffer's layout.
///
/// One home for these, so that the filters (Filter.h), the normals (Gradient.h) and the march
/// (IsoIntersector.h) compute the same numbers the same way.
///
/// NaN policy, the one for the whole renderer: a VolumeScene refuses a grid that holds a
/// non-finite value (see VolumeScene.h), so every kernel may assume finite voxels; nothing
/// downstream masks or propagates NaN.

#include <openvdb/openvdb.h>

#include <cmath>

namespace scanvdb::render::kernels {

using Leaf = openvdb::FloatTree::LeafNodeType;

/// Voxels per leaf edge, and the mask of a coordinate's position inside its leaf.
inline constexpr int kLeafDim = int(Leaf::DIM);
inline constexpr int kLeafMask = kLeafDim - 1;
/// Distance between neighbours along x, y and z in a leaf buffer (x slowest, z fastest).
inline constexpr int kStrideX = 1 << (2 * Leaf::LOG2DIM);
inline constexpr int kStrideY = 1 << Leaf::LOG2DIM;

/// Position of voxel @a ijk in its leaf's buffer.
inline int leafOffset(const openvdb::Coord& ijk) {
    return int(Leaf::coordToOffset(ijk));
}
/// Position of voxel @a ijk inside its leaf along one axis.
inline int inLeaf(int c) {
    return c & kLeafMask;
}
/// The origin of the leaf holding @a ijk.
inline openvdb::Coord leafOrigin(const openvdb::Coord& ijk) {
    return openvdb::Coord(ijk.x() & ~kLeafMask, ijk.y() & ~kLeafMask, ijk.z() & ~kLeafMask);
}

/// The cell holding index-space point @a p (its lower corner, floor() per axis), with @a p's
/// fraction inside it, p - floor(p), in @a frac: the first step of every sample. For
/// coordinates within int range, as every cell of a grid is. On x86-64, std::floor is one
/// instruction from SSE4.1 on (the build's default, docs/BUILDING.md) and a range check and a
/// branch per axis without it.
inline openvdb::Coord cellOf(const openvdb::Vec3d& p, openvdb::Vec3d& frac) {
    const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
    frac = openvdb::Vec3d(p.x() - fx, p.y() - fy, p.z() - fz);
    return openvdb::Coord(int(fx), int(fy), int(fz));
}

/// Catmull-Rom weights of the samples at offsets -1, 0, 1, 2 around fraction @a t, and their
/// derivatives with respect to t (when @a dw is given).
inline void catmullRomWeights(double t, double w[4], double dw[4] = nullptr) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
    w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
    if (!dw)
        return;
    dw[0] = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0);
    dw[1] = 0.5 * (9.0 * t2 - 10.0 * t);
    dw[2] = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0);
    dw[3] = 0.5 * (3.0 * t2 - 2.0 * t);
}

/// Uniform cubic B-spline weights of the coefficients at offsets -1, 0, 1, 2 around fraction
/// @a t, and their derivatives.
inline void bsplineWeights(double t, double w[4], double dw[4] = nullptr) {
    constexpr double sixth = 1.0 / 6.0;
    const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
    w[0] = s * s * s * sixth;
    w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) * sixth;
    w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * sixth;
    w[3] = t3 * sixth;
    if (!dw)
        return;
    dw[0] = -0.5 * s * s;
    dw[1] = 1.5 * t2 - 2.0 * t;
    dw[2] = -1.5 * t2 + t + 0.5;
    dw[3] = 0.5 * t2;
}

/// Separable evaluation of an N^3 block (x slowest, z fastest, as loadBlock() writes it) with
/// per-axis weights; returns the value and, when @a Grad, the gradient from the derivative
/// weights @a dwx, @a dwy, @a dwz into @a grad. The size and the gradient are template
/// arguments so that the loops unroll and the value-only form, the refinement's inner loop,
/// does no gradient work; the sums are taken in the same order either way, so both forms give
/// the same value to the last bit.
///
/// The sums run along y, then along x, over whole rows of N values along z, which stay apart
/// until the z weights meet them last: the innermost work is N independent lanes, which the
/// compiler turns into vector arithmetic, where reducing each row to one number first made
/// every add wait for the one before.
template <int N, bool Grad>
inline double tensorProduct(const float* block, const double* wx, const double* wy,
                            const double* wz, const double* dwx, const double* dwy,
                            const double* dwz, openvdb::Vec3d* grad) {
    // Along y, per x plane: sy[i][k] = sum_j wy[j] block[i][j][k], and with dwy into dy.
    double sy[N][N], dy[N][N];
    for (int i = 0; i < N; ++i) {
        for (int k = 0; k < N; ++k) {
            sy[i][k] = 0.0;
            if constexpr (Grad)
                dy[i][k] = 0.0;
        }
        for (int j = 0; j < N; ++j) {
            const float* row = block + (i * N + j) * N;
            for (int k = 0; k < N; ++k) {
                const double v = row[k];
                sy[i][k] += wy[j] * v;
                if constexpr (Grad)
                    dy[i][k] += dwy[j] * v;
            }
        }
    }
    // Along x: the row of values, and for the gradient its x and y derivatives.
    double s[N] = {}, sx[N] = {}, syy[N] = {};
    for (int i = 0; i < N; ++i) {
        for (int k = 0; k < N; ++k) {
            s[k] += wx[i] * sy[i][k];
            if constexpr (Grad) {
                sx[k] += dwx[i] * sy[i][k];
                syy[k] += wx[i] * dy[i][k];
            }
        }
    }
    // Along z.
    double value = 0.0, gx = 0.0, gy = 0.0, gz = 0.0;
    for (int k = 0; k < N; ++k) {
        value += wz[k] * s[k];
        if constexpr (Grad) {
            gx += wz[k] * sx[k];
            gy += wz[k] * syy[k];
            gz += dwz[k] * s[k];
        }
    }
    if constexpr (Grad)
        *grad = openvdb::Vec3d(gx, gy, gz);
    return value;
}

/// The value-only form of tensorProduct().
template <int N>
inline double tensorValue(const float* block, const double* wx, const double* wy,
                          const double* wz) {
    return tensorProduct<N, false>(block, wx, wy, wz, nullptr, nullptr, nullptr, nullptr);
}

/// The trilinear interpolant of a cell's 2^3 corners @a b (x slowest, z fastest) at fraction
/// (u, v, w), as three rounds of lerps: the march's sample, the cheapest form.
inline double trilinear(const float b[8], double u, double v, double w) {
    const double x00 = b[0] + (b[4] - b[0]) * u, x01 = b[1] + (b[5] - b[1]) * u;
    const double x10 = b[2] + (b[6] - b[2]) * u, x11 = b[3] + (b[7] - b[3]) * u;
    const double y0 = x00 + (x10 - x00) * v, y1 = x01 + (x11 - x01) * v;
    return y0 + (y1 - y0) * w;
}

} // namespace scanvdb::render::kernels
