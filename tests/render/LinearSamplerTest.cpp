/// @file LinearSamplerTest.cpp
/// @brief The cached trilinear sampler against the filter's own trilinear (per-sample block
/// reads through an accessor): the same value to the last bit along rays that cross leaf
/// faces, tiles, the background (where a block's widened range is one value and the sampler
/// reads no corner) and negative coordinates, with the march bricks kept and without them.

#include "scanvdb/render/LinearSampler.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <hwy/targets.h>

#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class LinearSamplerTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

TEST_F(LinearSamplerTest, EqualsTheFiltersTrilinearOnEveryPath) {
    auto grid = scanvdb::analysis::makeGaussianBlob(5, Vec3d(3.3, -4.1, 6.2), Coord(24));
    // Tiles of other values beside the leaves, at a leaf's and an internal node's size.
    grid->tree().addTile(1, Coord(-24, -24, -24), 0.4f, true);
    grid->tree().addTile(2, Coord(128, 0, 0), 0.7f, true);
    const auto acc = grid->getConstAccessor();
    for (std::size_t budget : {VolumeScene::kBrickBudgetFloor, std::size_t(0)}) {
        const VolumeScene scene(grid, SceneOptions{{}, budget, {}});
        LinearSampler sampler(scene);
        std::mt19937 rng(9);
        std::uniform_real_distribution<double> u(-30.0, 40.0), d(-1.0, 1.0);
        int compared = 0;
        for (int r = 0; r < 300; ++r) {
            // Consecutive samples along a ray, as the march takes them (the cache's case),
            // and a copy of the sampler that starts cold.
            const Vec3d o(u(rng), u(rng), u(rng));
            const Vec3d dir = Vec3d(d(rng), d(rng), d(rng)).unitSafe();
            LinearSampler cold(sampler);
            for (int k = 0; k < 80; ++k) {
                const Vec3d p = o + (0.37 * k) * dir;
                const float want = sampleValue(FilterKind::Linear, acc, p);
                ASSERT_EQ(sampler.sample(p), want) << p << " budget " << budget;
                ASSERT_EQ(cold.sample(p), want) << p;
                ++compared;
            }
        }
        EXPECT_EQ(compared, 300 * 80);
        if (budget == 0) {
            EXPECT_EQ(scene.marchBrick(Coord(0)), nullptr) << "the leaf path was taken";
        } else {
            EXPECT_NE(scene.marchBrick(Coord(0)), nullptr) << "the brick path was taken";
        }
    }
}

TEST_F(LinearSamplerTest, RunsEqualSampleBySample) {
    // The x-ray's and MIP's path: runs of evenly spaced samples, several at a time where a
    // block has a brick or one value, against sample() at each point, on every instruction set
    // this CPU has (those where runs do not pay take the scalar samples). Rays cross bricks,
    // leaves without bricks, tiles and the background.
    auto grid = scanvdb::analysis::makeGaussianBlob(5, Vec3d(3.3, -4.1, 6.2), Coord(24));
    grid->tree().addTile(1, Coord(-24, -24, -24), 0.4f, true);
    grid->tree().addTile(2, Coord(128, 0, 0), 0.7f, true);
    for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (std::size_t budget : {VolumeScene::kBrickBudgetFloor, std::size_t(0)}) {
            const VolumeScene scene(grid, SceneOptions{{}, budget, {}});
            LinearSampler runs(scene), single(scene);
            std::mt19937 rng(11);
            std::uniform_real_distribution<double> u(-30.0, 40.0), d(-1.0, 1.0), w(0.0, 1.0);
            int compared = 0;
            for (int r = 0; r < 300; ++r) {
                const Vec3d dir = Vec3d(d(rng), d(rng), d(rng)).unitSafe();
                const RaySteps s{
                    {u(rng), u(rng), u(rng)}, {dir.x(), dir.y(), dir.z()}, w(rng), 0.05 + w(rng)};
                const int first = int(10 * w(rng)), end = first + int(200 * w(rng));
                std::vector<float> out(std::size_t(std::max(end - first, 0)));
                runs.sampleRun(s, first, end, out.data());
                for (int k = first; k < end; ++k, ++compared) {
                    const Vec3d p = Vec3d(s.origin[0], s.origin[1], s.origin[2]) +
                                    dir * (s.t0 + (k + 0.5) * s.dt);
                    ASSERT_EQ(out[std::size_t(k - first)], single.sample(p))
                        << p << " budget " << budget << " " << hwy::TargetName(target);
                }
            }
            EXPECT_GT(compared, 20000);
        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

} // namespace
