/// @file Gradient.cpp
/// @brief Gradient operators for normals: OpenVDB's ISGradient stencils, analytic filter
/// gradients, a precomputed gradient grid and the course project's hand-written differences
/// (docs/ORIGINS.md).

#include <scanvdb/render/Gradient.h>

#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Kernels.h>

#include "scanvdb/core/Error.h"

#include <openvdb/math/Operators.h>

#include <algorithm>
#include <cmath>

namespace scanvdb::render {

namespace {

/// CD2 gradients at the 4^3 grid points around the cell of @a block (the 6^3 voxels from the
/// cell - (2,2,2)), interpolated with the Catmull-Rom weights @a wx, @a wy, @a wz: the same
/// sum as interpolating gridPointGradient(), but linear in the voxels, so it is three
/// separable passes with 6-tap difference weights over one block load.
openvdb::Vec3d cd2CatmullRom(const float* block, const double wx[4], const double wy[4],
                             const double wz[4]);

/// The course project's differences at @a ijk (docs/ORIGINS.md): (f(x+1) - f(x-1)) / 2 per
/// index axis.
openvdb::Vec3d handDifference(const FloatAccessor& acc, const openvdb::Coord& ijk);

} // namespace

GradientSampler::GradientSampler(const VolumeScene& scene, const GradientSettings& settings)
    : mScene(&scene), mMap(scene.grid().transform().baseMap()), mSettings(settings),
      mAcc(scene.grid().getConstAccessor()) {
    // Auto with the smoothing filter is that filter's analytic gradient, which reads the
    // voxels: it needs no B-spline coefficients.
    if (mSettings.kind == GradientKind::Auto && mSettings.filter == FilterKind::Smooth)
        mSettings.kind = GradientKind::Analytic;
    if ((mSettings.kind == GradientKind::Analytic && mSettings.filter == FilterKind::BSpline) ||
        mSettings.kind == GradientKind::Auto) {
        mCoeffAcc = std::make_unique<CoefficientAccessor>(scene.bsplineCoefficients());
    }
    if (mSettings.kind == GradientKind::Auto)
        mAutoThreshold = kAutoGradientPerNoise * scene.noiseSigma();
    if (mSettings.kind == GradientKind::Precomputed) {
        mGradAcc = std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(
            scene.gradientGrid().getConstAccessor());
    }
}

GradientSampler::GradientSampler(const GradientSampler& other)
    : GradientSampler(*other.mScene, other.mSettings) {}

GradientSampler::~GradientSampler() = default;

openvdb::Vec3d GradientSampler::gridPointGradient(const openvdb::Coord& ijk) {
    using namespace openvdb::math;
    switch (mSettings.kind) {
    case GradientKind::CD4:
        return ISGradient<CD_4TH>::result(mAcc, ijk);
    case GradientKind::CD6:
        return ISGradient<CD_6TH>::result(mAcc, ijk);
    case GradientKind::Precomputed:
        return mGradAcc->getValue(ijk);
    case GradientKind::HandFD: {
        const openvdb::Vec3d g = handDifference(mAcc, ijk);
        const double len = g.length();
        if (!(len > 0.0) || !std::isfinite(len))
            return openvdb::Vec3d(0);
        openvdb::Vec3d n = -g / len;
        if (mSettings.quantize8) {
            for (int a = 0; a < 3; ++a) {
                const auto c = static_cast<unsigned char>((n[a] + 1.0) / 2 * 255.);
                n[a] = 2.0 * c / 255.0 - 1.0;
            }
        }
        return -n;
    }
    default:
        return ISGradient<CD_2ND>::result(mAcc, ijk);
    }
}

openvdb::Vec3d GradientSampler::indexGradient(GradientKind kind, FilterKind filter,
                                              const openvdb::Vec3d& p, const float* block) {
    openvdb::Vec3d g(0);
    openvdb::Vec3d t;
    const openvdb::Coord cell = kernels::cellOf(p, t);
    if (kind == GradientKind::Analytic) {
        if (block && filter == blockFilter() && filter != FilterKind::Linear)
            return sampleBlockGradient(filter, block, t);
        if (mCoeffAcc && filter == FilterKind::BSpline)
            return sampleGradient(*mCoeffAcc, p);
        return sampleGradient(filter, mAcc, p);
    }
    if (filter == FilterKind::Linear) {
        // CD2 at the cell's 2^3 corners reads only the 4^3 voxels around the cell: one block
        // load instead of 48 lookups, with OpenVDB's CD2 arithmetic (ISGradient<CD_2ND>: float
        // differences times 0.5), so the same numbers as gridPointGradient().
        float block[64];
        if (kind == GradientKind::CD2)
            loadBlock(mAcc, cell.offsetBy(-1), 4, block);
        for (int i = 0; i < 8; ++i) {
            const int ix = (i >> 2) & 1, iy = (i >> 1) & 1, iz = i & 1;
            const double w =
                (ix ? t.x() : 1 - t.x()) * (iy ? t.y() : 1 - t.y()) * (iz ? t.z() : 1 - t.z());
            if (w == 0.0)
                continue;
            if (kind != GradientKind::CD2) {
                g += w * gridPointGradient(cell.offsetBy(ix, iy, iz));
                continue;
            }
            auto at = [&](int x, int y, int z) { return block[(x * 4 + y) * 4 + z]; };
            const int x = ix + 1, y = iy + 1, z = iz + 1;
            const openvdb::Vec3f d((at(x + 1, y, z) - at(x - 1, y, z)) * 0.5f,
                                   (at(x, y + 1, z) - at(x, y - 1, z)) * 0.5f,
                                   (at(x, y, z + 1) - at(x, y, z - 1)) * 0.5f);
            g += w * openvdb::Vec3d(d);
        }
        return g;
    }
    double wx[4], wy[4], wz[4];
    kernels::catmullRomWeights(t.x(), wx);
    kernels::catmullRomWeights(t.y(), wy);
    kernels::catmullRomWeights(t.z(), wz);
    if (kind == GradientKind::CD2) {
        float block[216];
        loadBlock(mAcc, cell.offsetBy(-2), 6, block);
        return cd2CatmullRom(block, wx, wy, wz);
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) {
                const double w = wx[i] * wy[j] * wz[k];
                if (w != 0.0)
                    g += w * gridPointGradient(cell.offsetBy(i - 1, j - 1, k - 1));
            }
    return g;
}

GradientKind GradientSampler::autoChoice(const openvdb::Vec3d& p) {
    if (mSettings.kind != GradientKind::Auto)
        return mSettings.kind;
    return autoTakesBSpline(indexGradient(GradientKind::Analytic, FilterKind::BSpline, p))
               ? GradientKind::Analytic
               : GradientKind::CD2;
}

std::optional<openvdb::Vec3d> GradientSampler::normal(const openvdb::Vec3d& p, const float* block) {
    if (!p.isFinite())
        return std::nullopt;
    openvdb::Vec3d g;
    if (mSettings.kind == GradientKind::Auto) {
        g = indexGradient(GradientKind::Analytic, FilterKind::BSpline, p, block);
        if (!autoTakesBSpline(g))
            g = indexGradient(GradientKind::CD2, FilterKind::Linear, p);
    } else {
        g = indexGradient(mSettings.kind, mSettings.filter, p, block);
    }
    // Below float resolution of the data's range per voxel the direction is rounding noise
    // (a cubic's derivative weights sum to zero only up to rounding on a plateau).
    const double scale = std::max(1e-30, double(mScene->maxValue()) - double(mScene->minValue()));
    if (mSettings.kind != GradientKind::Precomputed && !(g.length() > 1e-7 * scale)) {
        return std::nullopt;
    }
    // Precomputed holds world gradients already; HandFD deliberately stays in index space.
    if (mSettings.kind != GradientKind::Precomputed && mSettings.kind != GradientKind::HandFD) {
        g = mMap->applyIJT(g, p);
    }
    const double len = g.length();
    if (!(len > 0.0) || !std::isfinite(len))
        return std::nullopt;
    return -g / len;
}

namespace {

openvdb::Vec3d cd2CatmullRom(const float* block, const double wx[4], const double wy[4],
                             const double wz[4]) {
    // Per axis over the 6 voxels (offsets -2..3 from the cell): W[m] is the Catmull-Rom weight
    // of grid point m (zero at the two ends, which only the differences reach) and
    // D[m] = (W[m-1] - W[m+1]) / 2 the weight of voxel m in the interpolated central difference.
    double W[3][6], D[3][6];
    const double* w[3] = {wx, wy, wz};
    for (int a = 0; a < 3; ++a) {
        W[a][0] = W[a][5] = 0.0;
        for (int i = 0; i < 4; ++i)
            W[a][i + 1] = w[a][i];
        for (int m = 0; m < 6; ++m) {
            D[a][m] = 0.5 * ((m > 0 ? W[a][m - 1] : 0.0) - (m < 5 ? W[a][m + 1] : 0.0));
        }
    }
    double gx = 0.0, gy = 0.0, gz = 0.0;
    for (int i = 0; i < 6; ++i) {
        double sWW = 0.0, sDW = 0.0, sWD = 0.0;
        for (int j = 0; j < 6; ++j) {
            const float* row = block + (i * 6 + j) * 6;
            double rW = 0.0, rD = 0.0;
            for (int k = 0; k < 6; ++k) {
                rW += W[2][k] * row[k];
                rD += D[2][k] * row[k];
            }
            sWW += W[1][j] * rW;
            sDW += D[1][j] * rW;
            sWD += W[1][j] * rD;
        }
        gx += D[0][i] * sWW;
        gy += W[0][i] * sDW;
        gz += W[0][i] * sWD;
    }
    return openvdb::Vec3d(gx, gy, gz);
}

openvdb::Vec3d handDifference(const FloatAccessor& acc, const openvdb::Coord& ijk) {
    const double gx = (double(acc.getValue(ijk.offsetBy(1, 0, 0))) -
                       double(acc.getValue(ijk.offsetBy(-1, 0, 0)))) /
                      2.0;
    const double gy = (double(acc.getValue(ijk.offsetBy(0, 1, 0))) -
                       double(acc.getValue(ijk.offsetBy(0, -1, 0)))) /
                      2.0;
    const double gz = (double(acc.getValue(ijk.offsetBy(0, 0, 1))) -
                       double(acc.getValue(ijk.offsetBy(0, 0, -1)))) /
                      2.0;
    return openvdb::Vec3d(gx, gy, gz);
}

} // namespace

} // namespace scanvdb::render
