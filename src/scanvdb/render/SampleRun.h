#pragma once

/// @file SampleRun.h
/// @brief Trilinear samples at evenly spaced points of a ray, as many at a time as the CPU's
/// vectors hold, while the points stay in one 8^3 block: what x-ray and MIP take at every
/// step of every ray.
///
/// The kernel is written once with Highway and compiled for each instruction set Highway
/// targets above the build's baseline (on x86-64 at x86-64-v2: SSSE3, SSE4, AVX2, AVX-512);
/// the widest one the CPU has is chosen at run time. Every lane computes what
/// LinearSampler::sample() computes for its point, operation for operation and in the same
/// precision, and the file is built without fused multiply-adds, so the samples are the same
/// to the last bit on every target and every CPU (tests/render/SampleRunTest.cpp checks each
/// target the CPU runs).
///
/// Deliberately free of OpenVDB: the kernel's translation unit is compiled once per target.

namespace scanvdb::render {

/// Points p_k = origin + dir * (t0 + (k + 0.5) * dt) of an index-space ray: the midpoints of
/// a march's steps of length dt, computed as LinearSampler::stepPoint() computes them.
struct RaySteps {
    double origin[3];
    double dir[3];
    double t0;
    double dt;
};

/// One 8^3 block as a run of samples reads it: its march brick (VolumeScene::marchBrick(),
/// 9^3 values, x slowest, which holds the far faces too), or, where @a brick is null, the one
/// value every sample in the block has.
struct RunBlock {
    int origin[3];
    const float* brick;
    float value;
};

/// Writes samples k = @a first, @a first + 1, ... of @a steps to @a out[0], @a out[1], ... while
/// their points lie in @a block and k < @a end, and returns how many it wrote (0 where the point
/// of @a first is outside the block).
/// @warning Thread-safe: it reads the block and writes @a out only.
int sampleRun(const RunBlock& block, const RaySteps& steps, int first, int end, float* out);

/// How many of the steps from @a first (before @a end) sampleRun() would take in @a block,
/// without sampling them: where a MIP knows that a block cannot raise its maximum, it skips
/// the block's steps (the same points, so exactly those).
/// @warning Thread-safe.
int runLength(const RunBlock& block, const RaySteps& steps, int first, int end);

/// Whether sampleRun() is faster than scalar samples on this CPU: where a vector holds four
/// doubles or more (AVX2, AVX-512). With two (SSE), the corner gathers are emulated, and a
/// run is as fast as scalar samples or, without SSE4's rounding, half as fast (`scanvdb_bench
/// runs`, docs/BENCHMARKS.md).
bool sampleRunPays();

/// The instruction set sampleRun() uses on this CPU, as Highway names it ("AVX3", "AVX2",
/// "SSE4"): for `--stats` and the benchmarks.
const char* sampleRunTarget();

} // namespace scanvdb::render
