/// estimateNoise() against known noise: white Gaussian noise of a chosen deviation added to
/// smooth fields must be read back within a few percent, whatever the field's curvature; the
/// clean fields must read as (nearly) noise-free; flat fills and inactive voxels are ignored.

#include <scanvdb/volume/NoiseEstimate.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace scanvdb;
using openvdb::Coord;

namespace {
class NoiseEstimateTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

void addNoise(openvdb::FloatGrid& grid, double sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    for (auto it = grid.beginValueOn(); it; ++it)
        it.setValue(float(*it + noise(rng)));
}
} // namespace

TEST_F(NoiseEstimateTest, ReadsBackTheNoiseAddedToEveryScene) {
    for (const analysis::AnalyticScene& s : analysis::standardScenes()) {
        if (s.name == "noisy")
            continue; // it is one of the others plus noise
        const double clean = volume::estimateNoise(*s.grid);
        for (double sigma : {0.002, 0.01, 0.05}) {
            auto noisy = s.grid->deepCopy();
            addNoise(*noisy, sigma, 11);
            const double got = volume::estimateNoise(*noisy);
            EXPECT_NEAR(got, sigma, 0.15 * sigma + 2 * clean) << s.name << " sigma " << sigma;
        }
        // The clean field: a fourth difference sees almost nothing of a smooth field. The
        // Marschner-Lobb signal varies at 3.4 samples per period across z but slowly along it,
        // and the least axis is kept.
        EXPECT_LT(clean, 0.002) << s.name;
    }
}

TEST_F(NoiseEstimateTest, ASignalNearTheSamplingLimitAlongTwoAxesIsNotNoise) {
    // 0.1 sin(2 pi x / 3.4 + 0.5) + 0.1 sin(2 pi y / 3.4 + 1) + z / 40 over 48^3, with
    // Marschner-Lobb's 3.4 samples per period: a fourth difference along x or y reads it as
    // noise of about 0.07 (far above any noise added here), along z as none. A median of
    // the three axes pooled, the estimate's former rule, lands among the x and y runs.
    auto make = [](double sigma) {
        auto grid = openvdb::FloatGrid::create(0.f);
        auto acc = grid->getAccessor();
        std::mt19937 rng(3);
        std::normal_distribution<double> noise(0.0, sigma);
        const double twoPi = 2.0 * 3.141592653589793;
        for (int i = 0; i < 48; ++i)
            for (int j = 0; j < 48; ++j)
                for (int k = 0; k < 48; ++k) {
                    const double v = 0.1 * std::sin(twoPi * i / 3.4 + 0.5) +
                                     0.1 * std::sin(twoPi * j / 3.4 + 1.0) + k / 40.0;
                    acc.setValueOn(Coord(i, j, k), float(v + (sigma > 0 ? noise(rng) : 0.0)));
                }
        return grid;
    };
    EXPECT_LT(volume::estimateNoise(*make(0.0)), 1e-5);
    for (double sigma : {0.002, 0.02})
        EXPECT_NEAR(volume::estimateNoise(*make(sigma)), sigma, 0.06 * sigma) << sigma;
}

TEST_F(NoiseEstimateTest, AScanStoredMirroredReadsTheSame) {
    // 96^3 voxels of integer values (as a CT's), enough leaves that only some are read: the
    // same samples stored with i reversed give the same estimate to the bit, so the automatic
    // normal takes the same operator at every hit of either.
    constexpr int N = 96;
    std::mt19937 rng(9);
    std::normal_distribution<double> noise(0.0, 4.0);
    std::vector<float> v(std::size_t(N) * N * N);
    for (std::size_t n = 0; n < v.size(); ++n)
        v[n] = float(
            std::round(100.0 * std::sin(double(n % N) / 9.0) + double(n / N % N) + noise(rng)));
    auto plain = openvdb::FloatGrid::create(0.f), mirrored = openvdb::FloatGrid::create(0.f);
    auto a = plain->getAccessor(), b = mirrored->getAccessor();
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j)
            for (int k = 0; k < N; ++k) {
                const float x = v[(std::size_t(k) * N + std::size_t(j)) * N + std::size_t(i)];
                a.setValueOn(Coord(i, j, k), x);
                b.setValueOn(Coord(N - 1 - i, j, k), x);
            }
    const double got = volume::estimateNoise(*plain);
    EXPECT_EQ(volume::estimateNoise(*mirrored), got);
    EXPECT_NEAR(got, 4.0, 0.4);
}

TEST_F(NoiseEstimateTest, FlatFillsAndInactiveVoxelsAreLeftOut) {
    auto grid = openvdb::FloatGrid::create(0.f);
    // A 48^3 block: its lower half noisy and active, its upper half a flat active fill, and
    // beyond it inactive voxels of wild values.
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 0.03);
    std::uniform_real_distribution<double> wild(-100.0, 100.0);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 48; ++i)
        for (int j = 0; j < 48; ++j)
            for (int k = 0; k < 64; ++k) {
                const Coord c(i, j, k);
                if (k < 24)
                    acc.setValueOn(c, float(1.0 + noise(rng)));
                else if (k < 48)
                    acc.setValueOn(c, 2.f);
                else
                    acc.setValueOff(c, float(wild(rng)));
            }
    EXPECT_NEAR(volume::estimateNoise(*grid), 0.03, 0.03 * 0.06);
    EXPECT_EQ(volume::estimateNoise(*openvdb::FloatGrid::create(0.f)), 0.0);
}
