#pragma once

/// @file LinearSampler.h
/// @brief Trilinear samples of a scene's grid along a ray, with a one-block cache: the march of
/// the iso-surface, x-ray and MIP all take their samples here.
///
/// A ray's consecutive samples mostly fall in one 8^3 block, so the block's data is found
/// once: its march brick (VolumeScene::marchBrick(), which holds the far faces too, so every
/// cell of the block reads its 2^3 corners from it), else its leaf buffer, else, where the
/// block's range widened by its neighbours is one value (air, the inside of a tile), that
/// value without reading a corner, else a piecewise read through the accessor. Every path
/// gives the same value as sampleValue(FilterKind::Linear, ...) at the same point, to the last
/// bit: the trilinear lerps of eight equal corners give that value back.

#include "scanvdb/render/Filter.h"
#include "scanvdb/render/Kernels.h"
#include "scanvdb/render/SampleRun.h"
#include "scanvdb/render/VolumeScene.h"

#include <limits>

namespace scanvdb::render {

/// @warning Not thread-safe (it owns an accessor and the block cache): one per thread. A copy
/// shares the scene and starts with an empty cache.
class LinearSampler {
public:
    explicit LinearSampler(const VolumeScene& scene);
    LinearSampler(const LinearSampler& other);
    LinearSampler& operator=(const LinearSampler&) = delete;

    /// The trilinear interpolant of the grid at index-space point @a p (finite). Inline where
    /// the cached block answers (a constant block, a brick): an x-ray calls it for every
    /// sample, and the call itself showed in its profile (docs/BENCHMARKS.md, "Before and
    /// after: air in x-ray and MIP").
    float sample(const openvdb::Vec3d& p) {
        openvdb::Vec3d t;
        const openvdb::Coord c = kernels::cellOf(p, t);
        if (kernels::leafOrigin(c) != mBlockOrigin)
            enterBlock(c);
        if (mConstant)
            return mConstantValue;
        if (!mBrick)
            return sampleLeaf(c, t);
        // The block's brick holds the far faces too: every cell reads it directly.
        constexpr int N = VolumeScene::BrickDim;
        const float* q = mBrick + (kernels::inLeaf(c.x()) * N + kernels::inLeaf(c.y())) * N +
                         kernels::inLeaf(c.z());
        const float b[8] = {q[0],     q[1],         q[N],         q[N + 1],
                            q[N * N], q[N * N + 1], q[N * N + N], q[N * N + N + 1]};
        return float(kernels::trilinear(b, t.x(), t.y(), t.z()));
    }

    /// The point of step @a k: the one every sampleRun() lane and every caller computes, in
    /// the same operations (render/SampleRun.h).
    static openvdb::Vec3d stepPoint(const RaySteps& steps, int k) {
        return openvdb::Vec3d(steps.origin[0], steps.origin[1], steps.origin[2]) +
               openvdb::Vec3d(steps.dir[0], steps.dir[1], steps.dir[2]) *
                   (steps.t0 + (k + 0.5) * steps.dt);
    }

    /// Samples k = @a first .. @a end - 1 of @a steps, into @a out[0 .. end - first - 1]: the
    /// same values as sample() at each point (steps.origin + steps.dir * t), several at a time
    /// with SIMD (render::sampleRun()) wherever the block has a brick or one value and the
    /// CPU's vectors make that faster (render::sampleRunPays()).
    void sampleRun(const RaySteps& steps, int first, int end, float* out);

    /// As sampleRun(), but only while the points stay in the block of step @a first (< @a end):
    /// returns how many it took, at least one. A MIP asks block by block, so that it can skip
    /// the blocks that cannot raise its maximum.
    int sampleBlock(const RaySteps& steps, int first, int end, float* out);

private:
    /// Points the cache at the block holding cell @a c: its brick, else its leaf buffer, else
    /// whether its widened range is one value.
    void enterBlock(const openvdb::Coord& c);
    /// The sample in a block without a brick: from the leaf buffer, or through the accessor.
    float sampleLeaf(const openvdb::Coord& c, const openvdb::Vec3d& t);

    const VolumeScene* mScene;
    FloatAccessor mAcc;
    /// The block of the last sample: its march brick, or else its leaf buffer (both null: a
    /// tile or the background there).
    openvdb::Coord mBlockOrigin{std::numeric_limits<int>::max()};
    const float* mBrick = nullptr;
    const float* mLeafData = nullptr;
    /// Neither, and the block's widened range is one value: x-ray and MIP march through air,
    /// where every sample would otherwise read its corners piecewise. mConstantValue is then
    /// every sample's value there, as trilinear() of eight equal corners computes it (v + 0 * u,
    /// so -0 reads as +0).
    bool mConstant = false;
    float mConstantValue = 0.f;
    /// sampleRun() takes runs with SIMD (render/SampleRun.h: where they are faster).
    bool mRuns;
};

} // namespace scanvdb::render
