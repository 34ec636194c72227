/// @file BSplineCoefficientsTest.cpp
/// @brief The lazily built B-spline coefficients against the whole-grid prefilter: the same
/// numbers, built only where read, and the same whichever thread builds them.

#include "scanvdb/render/BSplineCoefficients.h"

#include "scanvdb/render/Filter.h"

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace scanvdb::render;
using openvdb::Coord;

namespace {

/// Voxels per super-block edge, and leaves per super-block (its table of slots).
constexpr int kSuper = 1 << BSplineCoefficients::SuperLog2;
constexpr size_t kSlots = size_t(kSuper / 8) * (kSuper / 8) * (kSuper / 8);

int floorDiv(int a, int b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/// Clusters of random voxels across super-block faces (x = 128, y = 128, z = 256) and at
/// negative coordinates, and a 128^3 tile of another value, on a background of 0.1.
openvdb::FloatGrid::Ptr scatteredGrid() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> dist(-1.f, 2.f);
    auto grid = openvdb::FloatGrid::create(0.1f);
    auto acc = grid->getAccessor();
    for (const Coord c : {Coord(120, -5, 3), Coord(-9, 124, 250), Coord(-140, -133, -8)})
        for (int i = 0; i < 14; ++i)
            for (int j = 0; j < 11; ++j)
                for (int k = 0; k < 13; ++k)
                    acc.setValueOn(c.offsetBy(i, j, k), dist(rng));
    grid->tree().addTile(2, Coord(256, 0, 0), 0.3f, true);
    return grid;
}

} // namespace

TEST(BSplineCoefficients, EqualTheWholeGridPrefilter) {
    // Every coefficient leaf of the whole-grid prefilter, read back from the lazy form, and
    // random points of the box (where neither has a leaf both read the background).
    const auto grid = scatteredGrid();
    const auto whole = prefilterBSpline(*grid);
    const BSplineCoefficients lazy(*grid);
    const CoefficientAccessor acc(lazy);
    double worst = 0.0;
    size_t compared = 0, equal = 0;
    for (auto leaf = whole->tree().cbeginLeaf(); leaf; ++leaf) {
        for (auto v = leaf->cbeginValueAll(); v; ++v, ++compared) {
            const float got = acc.getValue(v.getCoord());
            equal += got == *v;
            worst = std::max(worst, std::abs(double(got) - double(*v)));
        }
    }
    std::printf("lazy against whole-grid coefficients: %zu of %zu equal, max |difference| %.3g\n",
                equal, compared, worst);
    EXPECT_GT(compared, 1000000u);
    // The window cuts lines 16 voxels beyond its super-block: 0.268^16 of O(1) coefficients,
    // under a float ulp, so most are the same float and the rest one rounding apart.
    EXPECT_LT(worst, 1e-6);
    EXPECT_GT(double(equal), 0.99 * double(compared));
    const auto wholeAcc = whole->getConstAccessor();
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> u(-200, 420);
    for (int n = 0; n < 20000; ++n) {
        const Coord c(u(rng), u(rng), u(rng));
        ASSERT_EQ(acc.probeLeaf(c) != nullptr, wholeAcc.probeConstLeaf(c) != nullptr) << c;
        ASSERT_NEAR(acc.getValue(c), wholeAcc.getValue(c), 1e-6) << c;
    }
    // Every super-block is built now, and holds the whole prefilter's leaves.
    EXPECT_EQ(lazy.builtSuperBlocks(), lazy.superBlocks());
    lazy.buildAll();
    EXPECT_EQ(lazy.bytes(), whole->tree().leafCount() * 512 * sizeof(float) +
                                lazy.superBlocks() * kSlots * sizeof(std::int32_t));
}

TEST(BSplineCoefficients, BuildOnlyTheSuperBlocksRead) {
    // Two voxels 1920 apart: a super-block table follows the leaves, not the box, and reading
    // near one voxel builds its super-block only. The counts follow from the geometry: the
    // prefilter's leaves around a voxel are the 5^3 leaves within two of its own.
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(Coord(60), 1.f);
    grid->tree().setValueOn(Coord(1980), 1.f);
    const BSplineCoefficients lazy(*grid);
    const int leaf = 56, far = 1976; // the voxels' leaves, along each axis
    auto supersAlong = [](int from, int to) {
        return size_t(floorDiv(to, kSuper) - floorDiv(from, kSuper) + 1);
    };
    const size_t near = supersAlong(leaf - 16, leaf + 23), other = supersAlong(far - 16, far + 23);
    EXPECT_EQ(lazy.superBlocks(), near * near * near + other * other * other);
    EXPECT_EQ(lazy.builtSuperBlocks(), 0u);
    EXPECT_EQ(lazy.bytes(), 0u);
    const CoefficientAccessor acc(lazy);
    // The one-voxel impulse's coefficient: sqrt(3)^3 at the voxel (Unser: c[0] = sqrt(3) per
    // axis for a unit impulse on an infinite line).
    EXPECT_NEAR(acc.getValue(Coord(60)), std::pow(std::sqrt(3.0), 3), 1e-5);
    EXPECT_EQ(lazy.builtSuperBlocks(), 1u);
    // It holds the prefilter's leaves in the voxel's super-block, and a slot per leaf.
    size_t leaves = 0;
    for (int o = leaf - 16; o <= leaf + 16; o += 8)
        leaves += floorDiv(o, kSuper) == floorDiv(60, kSuper) ? 1 : 0;
    EXPECT_EQ(lazy.bytes(),
              leaves * leaves * leaves * 512 * sizeof(float) + kSlots * sizeof(std::int32_t));
    // Far from both: the background, and nothing built.
    EXPECT_EQ(acc.getValue(Coord(1000)), 0.f);
    EXPECT_EQ(acc.probeLeaf(Coord(1000)), nullptr);
    EXPECT_EQ(lazy.builtSuperBlocks(), 1u);
    for (int d = -12; d <= 12; ++d)
        EXPECT_EQ(acc.getValue(Coord(60 + d, 61, 58)), acc.getValue(Coord(1980 + d, 1981, 1978)))
            << d;
    // The line x = 48..72 at (y, z) = (61, 58) near each voxel (y and z in the voxel's
    // super-block).
    EXPECT_EQ(lazy.builtSuperBlocks(), supersAlong(48, 72) + supersAlong(1968, 1992));
}

TEST(BSplineCoefficients, ConcurrentFirstReadsGetTheSameCoefficients) {
    // Many threads reach unbuilt super-blocks at once, in no fixed order; each leaf must read
    // what a serial build gives.
    const auto grid = scatteredGrid();
    const BSplineCoefficients serial(*grid);
    serial.buildAll();
    std::vector<Coord> origins;
    for (int x = -160; x < 400; x += 8)
        for (int y = -160; y < 400; y += 8)
            for (int z = -40; z < 300; z += 8)
                origins.emplace_back(x, y, z);
    for (int round = 0; round < 3; ++round) {
        const BSplineCoefficients lazy(*grid);
        std::atomic<size_t> differing{0}, leaves{0};
        tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 16),
                          [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i != r.end(); ++i) {
                                  // Stride through the list so threads meet in super-blocks.
                                  const Coord& c =
                                      origins[(i * 7919 + size_t(round)) % origins.size()];
                                  const float *a = lazy.leaf(c), *b = serial.leaf(c);
                                  if ((a == nullptr) != (b == nullptr)) {
                                      ++differing;
                                      continue;
                                  }
                                  if (!a)
                                      continue;
                                  ++leaves;
                                  for (int n = 0; n < 512; ++n)
                                      differing += a[n] != b[n];
                              }
                          });
        EXPECT_EQ(differing.load(), 0u) << round;
        EXPECT_GT(leaves.load(), 1000u);
        EXPECT_EQ(lazy.builtSuperBlocks(), serial.builtSuperBlocks());
    }
}

TEST(BSplineCoefficients, EmptyGridHasNone) {
    auto grid = openvdb::FloatGrid::create(0.25f);
    const BSplineCoefficients lazy(*grid);
    EXPECT_EQ(lazy.superBlocks(), 0u);
    const CoefficientAccessor acc(lazy);
    EXPECT_EQ(acc.probeLeaf(Coord(3, 1, 2)), nullptr);
    EXPECT_NEAR(sampleValue(acc, openvdb::Vec3d(3.3, 1, 2)), 0.25f, 1e-7);
    lazy.buildAll();
    EXPECT_EQ(lazy.bytes(), 0u);
}
