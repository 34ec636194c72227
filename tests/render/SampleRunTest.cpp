/// @file SampleRunTest.cpp
/// @brief The SIMD run of trilinear samples against the scalar trilinear, on every instruction
/// set the CPU runs (Highway's test hook picks each in turn): the same value to the last bit
/// at every point, and the run (and runLength(), which only counts) stops exactly where its
/// points leave the block.

#include "scanvdb/render/SampleRun.h"
#include "scanvdb/render/Kernels.h"

#include <hwy/targets.h>

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

using namespace scanvdb::render;

namespace {

/// The point of step k, as the scalar sampler's callers compute it.
openvdb::Vec3d pointOf(const RaySteps& s, int k) {
    const openvdb::Vec3d o(s.origin[0], s.origin[1], s.origin[2]);
    const openvdb::Vec3d d(s.dir[0], s.dir[1], s.dir[2]);
    return o + d * (s.t0 + (k + 0.5) * s.dt);
}

/// The scalar truth: the cell's 2^3 corners from the 9^3 brick, kernels::trilinear().
float scalarSample(const RunBlock& b, const openvdb::Vec3d& p) {
    openvdb::Vec3d t;
    const openvdb::Coord c = kernels::cellOf(p, t);
    if (!b.brick)
        return b.value;
    const float* q = b.brick + ((c.x() & 7) * 9 + (c.y() & 7)) * 9 + (c.z() & 7);
    const float corners[8] = {q[0], q[1], q[9], q[10], q[81], q[82], q[90], q[91]};
    return float(kernels::trilinear(corners, t.x(), t.y(), t.z()));
}

bool inBlock(const RunBlock& b, const openvdb::Vec3d& p) {
    openvdb::Vec3d t;
    const openvdb::Coord o = kernels::leafOrigin(kernels::cellOf(p, t));
    return o.x() == b.origin[0] && o.y() == b.origin[1] && o.z() == b.origin[2];
}

/// Random runs through one block (positive and negative origins, every direction, steps from
/// a hundredth of a voxel to two), each compared sample by sample with the scalar truth.
/// Returns the number of samples compared.
int compareRuns(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> value(-3.f, 3.f);
    std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
    std::vector<float> brick(729);
    for (float& v : brick)
        v = value(rng);
    int compared = 0;
    for (int r = 0; r < 2000; ++r) {
        const int ox = 8 * int(std::floor(sym(rng) * 40)), oy = 8 * int(std::floor(sym(rng) * 40)),
                  oz = 8 * int(std::floor(sym(rng) * 40));
        const RunBlock block{{ox, oy, oz}, r % 5 == 0 ? nullptr : brick.data(), value(rng)};
        RaySteps s{{ox + 8 * unit(rng), oy + 8 * unit(rng), oz + 8 * unit(rng)},
                   {sym(rng), sym(rng), sym(rng)},
                   -0.5 * unit(rng),
                   0.01 + 2.0 * unit(rng) * unit(rng)};
        if (r % 7 == 0) { // axis-aligned, as a face view's rays are
            s.dir[0] = s.dir[1] = 0.0;
            s.dir[2] = r % 2 ? 1.0 : -1.0;
        }
        const int first = int(unit(rng) * 3), end = first + 1 + int(unit(rng) * 300);
        std::vector<float> out(std::size_t(end - first), -99.f);
        const int took = sampleRun(block, s, first, end, out.data());
        // Where the run must stop: the first step at or after `first` outside the block.
        int want = 0;
        while (first + want < end && inBlock(block, pointOf(s, first + want)))
            ++want;
        EXPECT_EQ(took, want) << "run " << r;
        EXPECT_EQ(runLength(block, s, first, end), want) << "run " << r;
        for (int j = 0; j < std::min(took, want); ++j, ++compared) {
            const float truth = scalarSample(block, pointOf(s, first + j));
            if (out[std::size_t(j)] != truth) {
                ADD_FAILURE() << "run " << r << " step " << first + j << ": " << out[std::size_t(j)]
                              << " against " << truth;
                return compared;
            }
        }
        // Nothing written past the run.
        for (int j = took; j < end - first; ++j)
            EXPECT_EQ(out[std::size_t(j)], -99.f) << "run " << r << " step " << first + j;
    }
    return compared;
}

TEST(SampleRunTest, EqualsTheScalarTrilinearOnEveryInstructionSet) {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    ASSERT_FALSE(targets.empty());
    for (const std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        // The dispatch really moved to this target: the kernel reports the one it runs.
        EXPECT_EQ(std::string(sampleRunTarget()), hwy::TargetName(target));
        EXPECT_GT(compareRuns(7), 20000) << hwy::TargetName(target);
    }
    hwy::SetSupportedTargetsForTest(0);
}

TEST(SampleRunTest, TakesNothingWhereTheFirstPointIsOutside) {
    std::vector<float> brick(729, 1.f);
    const RunBlock block{{0, 0, 0}, brick.data(), 0.f};
    // Step 0's point is (8.25, 1, 1): the next block in x.
    const RaySteps s{{8.0, 1.0, 1.0}, {1.0, 0.0, 0.0}, 0.0, 0.5};
    float out[4] = {-1.f, -1.f, -1.f, -1.f};
    EXPECT_EQ(sampleRun(block, s, 0, 4, out), 0);
    EXPECT_EQ(out[0], -1.f);
    // Backwards from inside, it runs to x = 0.25 (steps 0 .. 15 of 0.5 from x = 8).
    const RaySteps back{{8.0, 1.0, 1.0}, {-1.0, 0.0, 0.0}, 0.0, 0.5};
    std::vector<float> run(40, -1.f);
    EXPECT_EQ(sampleRun(block, back, 0, 40, run.data()), 16);
    EXPECT_EQ(run[15], 1.f);
    EXPECT_EQ(run[16], -1.f);
}

} // namespace
