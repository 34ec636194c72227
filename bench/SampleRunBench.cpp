/// @file SampleRunBench.cpp
/// @brief `scanvdb_bench runs`: what the SIMD run of trilinear samples (render/SampleRun.h)
/// gains over scalar samples, by the length of the run, on each instruction set the CPU has.
/// An x-ray's runs are as long as its ray stays in a block (about 14 samples at the default
/// step on the MRI head); the iso march's spans between skipped sub-blocks hold about 4.
/// Both sides sample the same points of one 9^3 brick at half a voxel apart, in directions
/// drawn at random; the scalar side is LinearSampler's brick path (kernels::trilinear), and
/// the two sides' samples are compared, so that a mismatch shows.

#include "BenchCommands.h"

#include <scanvdb/render/Kernels.h>
#include <scanvdb/render/SampleRun.h>

#include <hwy/targets.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

namespace scanvdb::bench {

namespace {

using render::RaySteps;
using render::RunBlock;
using Clock = std::chrono::steady_clock;

constexpr int kRuns = 20000;

/// kRuns rays whose first @a length steps of half a voxel all lie in the block at the origin.
std::vector<RaySteps> makeRuns(const RunBlock& block, int length, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<RaySteps> runs;
    std::vector<float> scratch(static_cast<std::size_t>(length));
    while (int(runs.size()) < kRuns) {
        RaySteps s{{8 * u(rng), 8 * u(rng), 8 * u(rng)},
                   {u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5},
                   0.0,
                   0.5};
        const double n = std::sqrt(s.dir[0] * s.dir[0] + s.dir[1] * s.dir[1] + s.dir[2] * s.dir[2]);
        for (double& d : s.dir)
            d /= n;
        if (render::sampleRun(block, s, 0, length, scratch.data()) == length)
            runs.push_back(s);
    }
    return runs;
}

float scalarSample(const float* brick, const RaySteps& s, int k) {
    const openvdb::Vec3d o(s.origin[0], s.origin[1], s.origin[2]), d(s.dir[0], s.dir[1], s.dir[2]);
    openvdb::Vec3d t;
    const openvdb::Coord c = render::kernels::cellOf(o + d * (s.t0 + (k + 0.5) * s.dt), t);
    const float* q = brick + ((c.x() & 7) * 9 + (c.y() & 7)) * 9 + (c.z() & 7);
    const float b[8] = {q[0], q[1], q[9], q[10], q[81], q[82], q[90], q[91]};
    return float(render::kernels::trilinear(b, t.x(), t.y(), t.z()));
}

} // namespace

int runSampleRunBench(const SampleRunBenchOptions& options) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> value(0.f, 1.f);
    std::vector<float> brick(729);
    for (float& v : brick)
        v = value(rng);
    const RunBlock block{{0, 0, 0}, brick.data(), 0.f};

    std::printf(
        "| instruction set | run length | scalar ns/sample | run ns/sample | run / scalar |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (const int length : options.lengths) {
            const std::vector<RaySteps> runs = makeRuns(block, length, rng);
            std::vector<float> scalar(static_cast<std::size_t>(length)),
                runOut(static_cast<std::size_t>(length));
            for (const RaySteps& s : runs) { // untimed: both sides give the same samples
                render::sampleRun(block, s, 0, length, runOut.data());
                for (int k = 0; k < length; ++k)
                    if (runOut[std::size_t(k)] != scalarSample(brick.data(), s, k))
                        throw std::runtime_error("a run's sample differs from the scalar one");
            }
            double bestScalar = 1e30, bestRun = 1e30;
            for (int rep = 0; rep < options.repeats; ++rep) {
                float sink = 0.f;
                const auto a = Clock::now();
                for (const RaySteps& s : runs) {
                    for (int k = 0; k < length; ++k)
                        scalar[std::size_t(k)] = scalarSample(brick.data(), s, k);
                    sink += scalar[std::size_t(length - 1)];
                }
                const auto b = Clock::now();
                for (const RaySteps& s : runs) {
                    render::sampleRun(block, s, 0, length, runOut.data());
                    sink += runOut[std::size_t(length - 1)];
                }
                const auto c = Clock::now();
                if (!std::isfinite(sink)) // keeps both loops' results alive
                    throw std::runtime_error("a sample is not finite");
                bestScalar = std::min(bestScalar, std::chrono::duration<double>(b - a).count());
                bestRun = std::min(bestRun, std::chrono::duration<double>(c - b).count());
            }
            const double perSample = 1e9 / (double(kRuns) * length);
            std::printf("| %s | %d | %.2f | %.2f | %.2fx |\n", render::sampleRunTarget(), length,
                        bestScalar * perSample, bestRun * perSample, bestScalar / bestRun);
        }
    }
    hwy::SetSupportedTargetsForTest(0);
    return 0;
}

} // namespace scanvdb::bench
