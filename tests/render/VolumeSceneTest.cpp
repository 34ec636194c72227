/// @file VolumeSceneTest.cpp
/// @brief VolumeScene's bounds, value range and block ranges against a brute-force scan of
/// the grid's voxels.

#include <scanvdb/analysis/AnalyticScene.h>
#include <scanvdb/render/VolumeScene.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {
class VolumeSceneTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};
} // namespace

TEST_F(VolumeSceneTest, BoundsAndRangeOfTheVoxels) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-2.f, 5.f);
    auto grid =
        scanvdb::analysis::sampleField([&](const Vec3d&) { return u(rng); }, Coord(13, 9, 20),
                                       scanvdb::analysis::scaleTranslate({0.5, 1, 2}, {10, 0, -4}));
    float lo = grid->background(), hi = grid->background();
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        lo = std::min(lo, *it);
        hi = std::max(hi, *it);
    }
    const VolumeScene scene(grid);
    EXPECT_EQ(scene.minValue(), lo);
    EXPECT_EQ(scene.maxValue(), hi);
    EXPECT_EQ(scene.indexBounds(), openvdb::CoordBBox(Coord(0), Coord(12, 8, 19)));
    // World box: the voxel cells, half a voxel beyond the centres on each side.
    const openvdb::BBoxd w = scene.worldBounds();
    EXPECT_NEAR(w.min().x(), 10 - 0.25, 1e-12);
    EXPECT_NEAR(w.max().x(), 10 + 12.5 * 0.5, 1e-12);
    EXPECT_NEAR(w.min().z(), -4 - 1.0, 1e-12);
    EXPECT_NEAR(w.max().z(), -4 + 19.5 * 2, 1e-12);
}

TEST_F(VolumeSceneTest, BlockRangesCoverTheirNeighbourhood) {
    // Each block's range must hold every value within one block of it (the apron of any
    // filter evaluated inside), checked against the voxels themselves.
    auto grid = scanvdb::analysis::makeGaussianBlob(6, Vec3d(15.2, 14.7, 16.1), Coord(32));
    const VolumeScene scene(grid);
    auto acc = grid->getConstAccessor();
    for (int bx = 0; bx < 4; ++bx)
        for (int by = 0; by < 4; ++by)
            for (int bz = 0; bz < 4; ++bz) {
                const Coord origin(bx * 8, by * 8, bz * 8);
                const VolumeScene::Range r = scene.blockRange(origin);
                float lo = 1e30f, hi = -1e30f;
                for (int i = -8; i < 16; ++i)
                    for (int j = -8; j < 16; ++j)
                        for (int k = -8; k < 16; ++k) {
                            const float v = acc.getValue(origin.offsetBy(i, j, k));
                            lo = std::min(lo, v);
                            hi = std::max(hi, v);
                        }
                EXPECT_LE(r.min, lo) << origin;
                EXPECT_GE(r.max, hi) << origin;
                // Tight: the range is exactly the neighbourhood's (no slack is added).
                EXPECT_EQ(r.min, lo) << origin;
                EXPECT_EQ(r.max, hi) << origin;
            }
    // Far outside the table: the background's range.
    const VolumeScene::Range far = scene.blockRange(Coord(1000));
    EXPECT_EQ(far.min, grid->background());
    EXPECT_EQ(far.max, grid->background());
}

TEST_F(VolumeSceneTest, EmptyGridHasEmptyBounds) {
    const VolumeScene scene(openvdb::FloatGrid::create(0.f));
    EXPECT_TRUE(scene.empty());
    EXPECT_TRUE(scene.indexBounds().empty());
}
