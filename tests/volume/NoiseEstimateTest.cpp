/// estimateNoise() against known noise: white Gaussian noise of a chosen deviation added to
/// smooth fields must be read back within a few percent, whatever the field's curvature; the
/// clean fields must read as (nearly) noise-free; flat fills and inactive voxels are ignored.

#include <scanvdb/volume/NoiseEstimate.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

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
        // The clean field: a fourth difference sees almost nothing of a smooth field (the
        // Marschner-Lobb signal, at 3.4 samples per period, is the roughest of them).
        EXPECT_LT(clean, s.name == "marschner-lobb" ? 0.05 : 0.002) << s.name;
    }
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
