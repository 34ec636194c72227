/// @file FilterTest.cpp
/// @brief Reconstruction filters against independent truth: interpolation at grid points,
/// analytic gradients against finite differences, and accuracy on a smooth field.

#include "scanvdb/render/Filter.h"
#include "scanvdb/core/Error.h"
#include "scanvdb/render/BSplineCoefficients.h"
#include "scanvdb/render/VolumeScene.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class FilterTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// A rough, non-smooth grid: random values, so interpolation cannot pass by smoothness.
openvdb::FloatGrid::Ptr makeNoise(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(0.f, 1.f);
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                acc.setValueOn(Coord(i, j, k), dist(rng));
    return grid;
}

} // namespace

TEST_F(FilterTest, ApronIsTheSupportBeyondTheCell) {
    EXPECT_EQ(filterApron(FilterKind::Linear), 1);
    EXPECT_EQ(filterApron(FilterKind::BSpline), 2);
    EXPECT_EQ(filterApron(FilterKind::Smooth), 2);
}

TEST_F(FilterTest, InterpolatingFiltersReproduceVoxelValues) {
    auto grid = makeNoise(20, 1);
    VolumeScene scene(grid);
    auto acc = grid->getConstAccessor();
    const auto coeffGrid = prefilterBSpline(*grid);
    auto coeff = coeffGrid->getConstAccessor();
    double worstLinear = 0, worstCR = 0, worstBS = 0;
    for (int i = -3; i < 23; ++i) {
        for (int j = -3; j < 23; j += 3) {
            for (int k = -3; k < 23; k += 2) {
                const Coord ijk(i, j, k);
                const double v = acc.getValue(ijk);
                worstLinear = std::max(
                    worstLinear, std::abs(sampleValue(FilterKind::Linear, acc, ijk.asVec3d()) - v));
                worstCR = std::max(
                    worstCR, std::abs(sampleValue(FilterKind::CatmullRom, acc, ijk.asVec3d()) - v));
                worstBS = std::max(
                    worstBS, std::abs(sampleValue(FilterKind::BSpline, coeff, ijk.asVec3d()) - v));
            }
        }
    }
    EXPECT_LT(worstLinear, 1e-6);
    EXPECT_LT(worstCR, 1e-6);
    // Prefiltered in double, stored in float: a few float ulps of the O(1) coefficients.
    EXPECT_LT(worstBS, 2e-6);
    // The smoothing B-spline (no prefilter) must NOT reproduce the noise.
    double unfiltered = 0;
    for (int i = 2; i < 18; ++i) {
        const Coord ijk(i, 7, 9);
        unfiltered = std::max(unfiltered,
                              double(std::abs(sampleValue(FilterKind::Smooth, acc, ijk.asVec3d()) -
                                              acc.getValue(ijk))));
    }
    EXPECT_GT(unfiltered, 0.05);
}

TEST_F(FilterTest, AnalyticGradientMatchesFiniteDifferenceOfValue) {
    auto grid = makeNoise(16, 2);
    VolumeScene scene(grid);
    auto acc = grid->getConstAccessor();
    const auto coeffGrid = prefilterBSpline(*grid);
    auto coeff = coeffGrid->getConstAccessor();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> pos(2.1, 13.9);
    for (auto kind :
         {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline, FilterKind::Smooth}) {
        const auto& a = kind == FilterKind::BSpline ? coeff : acc;
        double worst = 0;
        for (int n = 0; n < 200; ++n) {
            const Vec3d p(pos(rng), pos(rng), pos(rng));
            float value = 0;
            const Vec3d g = sampleGradient(kind, a, p, &value);
            EXPECT_NEAR(value, sampleValue(kind, a, p), 1e-6);
            const double h = 1e-3; // stays inside one cell unless p is within h of a face
            for (int axis = 0; axis < 3; ++axis) {
                Vec3d dp(0);
                dp[axis] = h;
                if (std::floor(p[axis] + h) != std::floor(p[axis] - h))
                    continue;
                const double fd =
                    (double(sampleValue(kind, a, p + dp)) - double(sampleValue(kind, a, p - dp))) /
                    (2 * h);
                worst = std::max(worst, std::abs(fd - g[axis]));
            }
        }
        // float values differenced over 2e-3: ~1e-7 / 2e-3 = 5e-5 of noise, O(h^2) bias.
        EXPECT_LT(worst, 3e-4) << kFilterNames.name(kind);
    }
}

TEST_F(FilterTest, SmoothAddsAThirdOfAVoxelSquaredPerQuadraticAxis) {
    // The cubic B-spline kernel has unit sum, zero mean and variance 1/3 per axis, and the
    // smoothing filter weighs the voxels themselves: a quadratic a x^2 reads as a (x^2 + 1/3)
    // and every linear term is kept. So f = 0.01 (x^2 + 2 y^2 - z^2) + 0.3 x - 0.2 z + 1 reads
    // as f + 0.01 (1 + 2 - 1) / 3 everywhere two voxels inside the data, and its analytic
    // gradient is f's exactly.
    auto field = [](const Vec3d& p) {
        return 0.01 * (p.x() * p.x() + 2 * p.y() * p.y() - p.z() * p.z()) + 0.3 * p.x() -
               0.2 * p.z() + 1.0;
    };
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = -8; i <= 8; ++i)
        for (int j = -8; j <= 8; ++j)
            for (int k = -8; k <= 8; ++k)
                acc.setValueOn(Coord(i, j, k), float(field(Vec3d(i, j, k))));
    const FloatAccessor read = grid->getConstAccessor();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(-5.9, 5.9);
    double worstValue = 0, worstGrad = 0, worstInterpolating = 0;
    for (int n = 0; n < 300; ++n) {
        const Vec3d p(pos(rng), pos(rng), pos(rng));
        float value = 0;
        const Vec3d g = sampleGradient(FilterKind::Smooth, read, p, &value);
        const Vec3d truth(0.02 * p.x() + 0.3, 0.04 * p.y(), -0.02 * p.z() - 0.2);
        worstValue = std::max(worstValue, std::abs(value - (field(p) + 0.02 / 3.0)));
        worstGrad = std::max(worstGrad, (g - truth).length());
        // Catmull-Rom reproduces quadratics: the shift is the smoothing's, not the cubics'.
        worstInterpolating = std::max(
            worstInterpolating, std::abs(sampleValue(FilterKind::CatmullRom, read, p) - field(p)));
    }
    // Values up to ~2.9 stored in float: a few ulps.
    EXPECT_LT(worstValue, 2e-6);
    EXPECT_LT(worstGrad, 2e-6);
    EXPECT_LT(worstInterpolating, 2e-6);
}

TEST_F(FilterTest, SmoothLeavesWhiteNoiseTheNormOfItsWeights) {
    // At a voxel the B-spline's weights are 1/6, 4/6, 1/6 per axis, whose squares sum to 1/2:
    // white noise of deviation s reads with deviation s sqrt(1/8) = 0.354 s there. The
    // prefiltered B-spline interpolates, so it reads the noise back whole.
    std::mt19937 rng(5);
    std::normal_distribution<float> noise(0.f, 1.f);
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    const int n = 48;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                acc.setValueOn(Coord(i, j, k), noise(rng));
    const FloatAccessor read = grid->getConstAccessor();
    const auto coeffGrid = prefilterBSpline(*grid);
    const FloatAccessor coeff = coeffGrid->getConstAccessor();
    double sumSmooth = 0, sumPre = 0, sumRaw = 0;
    long count = 0;
    for (int i = 2; i < n - 2; ++i)
        for (int j = 2; j < n - 2; ++j)
            for (int k = 2; k < n - 2; ++k) {
                const Vec3d p(i, j, k);
                const double raw = read.getValue(Coord(i, j, k));
                sumSmooth += std::pow(double(sampleValue(FilterKind::Smooth, read, p)), 2);
                sumPre += std::pow(double(sampleValue(FilterKind::BSpline, coeff, p)), 2);
                sumRaw += raw * raw;
                ++count;
            }
    const double raw = std::sqrt(sumRaw / count);
    // 85,000 values, correlated over the kernel's 27 voxels: the ratio is good to about 1%.
    EXPECT_NEAR(std::sqrt(sumSmooth / count) / raw, std::sqrt(0.125), 0.01);
    EXPECT_NEAR(std::sqrt(sumPre / count) / raw, 1.0, 1e-5);
}

TEST_F(FilterTest, CubicFiltersBeatTrilinearOnSmoothField) {
    // Gaussian blob sigma = 6 voxels: compare to the analytic field between grid points.
    const double sigma = 6;
    const Vec3d c(16.3, 15.7, 16.1);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(33));
    VolumeScene scene(grid);
    auto acc = grid->getConstAccessor();
    const auto coeffGrid = prefilterBSpline(*grid);
    auto coeff = coeffGrid->getConstAccessor();
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> pos(6, 26);
    double errLinear = 0, errCR = 0, errBS = 0;
    for (int n = 0; n < 2000; ++n) {
        const Vec3d p(pos(rng), pos(rng), pos(rng));
        const double truth = std::exp(-(p - c).lengthSqr() / (2 * sigma * sigma));
        errLinear = std::max(errLinear, std::abs(sampleValue(FilterKind::Linear, acc, p) - truth));
        errCR = std::max(errCR, std::abs(sampleValue(FilterKind::CatmullRom, acc, p) - truth));
        errBS = std::max(errBS, std::abs(sampleValue(FilterKind::BSpline, coeff, p) - truth));
    }
    std::printf("max |f - truth| sigma=6: linear %.3g catmullrom %.3g bspline %.3g\n", errLinear,
                errCR, errBS);
    // Measured: linear 8.6e-3, Catmull-Rom 2.2e-4, prefiltered B-spline 1.4e-5.
    EXPECT_LT(errLinear, 0.012);
    EXPECT_LT(errCR, 4e-4);
    EXPECT_LT(errBS, 4e-5);
    EXPECT_GT(errLinear, 10 * errCR);
    EXPECT_GT(errCR, 5 * errBS);
}

TEST_F(FilterTest, EmptyGridPrefiltersToEmpty) {
    auto grid = openvdb::FloatGrid::create(0.25f);
    auto coeff = prefilterBSpline(*grid);
    EXPECT_TRUE(coeff->empty());
    EXPECT_EQ(coeff->background(), 0.25f);
    EXPECT_NEAR(sampleValue(FilterKind::BSpline, coeff->getConstAccessor(), Vec3d(3.3, 1, 2)),
                0.25f, 1e-7);
}

namespace {

/// The B-spline coefficients of one line by the other method: the interpolation condition
/// (c[k-1] + 4 c[k] + c[k+1]) / 6 = s[k] solved as a tridiagonal system (Thomas), zero
/// beyond the ends, in double.
void solveLine(std::vector<double>& s) {
    const size_t n = s.size();
    std::vector<double> cp(n);
    double prev = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const double m = 4.0 / 6.0 - (k ? (1.0 / 6.0) * cp[k - 1] : 0.0);
        cp[k] = (1.0 / 6.0) / m;
        s[k] = (s[k] - (k ? (1.0 / 6.0) * prev : 0.0)) / m;
        prev = s[k];
    }
    for (size_t k = n - 1; k-- > 0;)
        s[k] -= cp[k] * s[k + 1];
}

/// Dense reference coefficients over @a box (which must hold the signal with a wide margin).
std::vector<double> denseCoefficients(const openvdb::FloatGrid& grid,
                                      const openvdb::CoordBBox& box) {
    const Coord d = box.dim();
    const size_t nx = size_t(d.x()), ny = size_t(d.y()), nz = size_t(d.z());
    std::vector<double> c(nx * ny * nz);
    auto at = [&](size_t i, size_t j, size_t k) { return (i * ny + j) * nz + k; };
    auto acc = grid.getConstAccessor();
    for (size_t i = 0; i < nx; ++i)
        for (size_t j = 0; j < ny; ++j)
            for (size_t k = 0; k < nz; ++k)
                c[at(i, j, k)] = double(acc.getValue(box.min().offsetBy(int(i), int(j), int(k)))) -
                                 grid.background();
    std::vector<double> line;
    for (int axis = 0; axis < 3; ++axis) {
        const size_t n = axis == 0 ? nx : axis == 1 ? ny : nz;
        for (size_t a = 0; a < (axis == 0 ? ny : nx); ++a)
            for (size_t b = 0; b < (axis == 2 ? ny : nz); ++b) {
                line.resize(n);
                auto idx = [&](size_t t) {
                    return axis == 0 ? at(t, a, b) : axis == 1 ? at(a, t, b) : at(a, b, t);
                };
                for (size_t t = 0; t < n; ++t)
                    line[t] = c[idx(t)];
                solveLine(line);
                for (size_t t = 0; t < n; ++t)
                    c[idx(t)] = line[t];
            }
    }
    for (double& v : c)
        v += grid.background();
    return c;
}

} // namespace

TEST_F(FilterTest, SparsePrefilterMatchesADenseTridiagonalSolve) {
    // Scattered clusters of random voxels, a background of 0.1, gaps of empty leaves between
    // them: the sparse prefilter must equal the dense solve of the interpolation condition.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> dist(-1.f, 2.f);
    auto grid = openvdb::FloatGrid::create(0.1f);
    auto acc = grid->getAccessor();
    for (const Coord c : {Coord(0, 0, 0), Coord(21, -5, 3), Coord(-9, 30, 17), Coord(40, 40, -20)})
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 5; ++j)
                for (int k = 0; k < 7; ++k)
                    acc.setValueOn(c.offsetBy(i, j, k), dist(rng));
    const auto coeff = prefilterBSpline(*grid);
    openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    box.expand(40);
    const std::vector<double> ref = denseCoefficients(*grid, box);
    auto c = coeff->getConstAccessor();
    double worst = 0.0;
    size_t n = 0;
    for (auto it = box.begin(); it; ++it, ++n)
        worst = std::max(worst, std::abs(double(c.getValue(*it)) - ref[n]));
    std::printf("sparse prefilter against the dense solve: max |difference| %.3g\n", worst);
    EXPECT_LT(worst, 4e-6); // float rounding of coefficients of order 5 over three passes
}

TEST_F(FilterTest, PrefilterCostFollowsTheLeavesNotTheBox) {
    // Two voxels 800 apart: the coefficients hold two neighbourhoods of 5^3 leaves, and the
    // far one equals the near one shifted (the filter is translation invariant).
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(Coord(0), 1.f);
    grid->tree().setValueOn(Coord(800), 1.f);
    const auto coeff = prefilterBSpline(*grid);
    EXPECT_EQ(coeff->tree().leafCount(), 2u * 125u);
    auto c = coeff->getConstAccessor();
    for (int d = -12; d <= 12; ++d) {
        EXPECT_EQ(c.getValue(Coord(d, 1, -2)), c.getValue(Coord(800 + d, 801, 798))) << d;
    }
    // The one-voxel impulse's coefficient: sqrt(3)^3 at the voxel (Unser: c[0] = sqrt(3) per
    // axis for a unit impulse on an infinite line).
    EXPECT_NEAR(c.getValue(Coord(0)), std::pow(std::sqrt(3.0), 3), 1e-5);
}
