/// @file LinearSampler.cpp
/// @brief Trilinear samples through a one-block cache of march bricks and leaf buffers.

#include <scanvdb/render/LinearSampler.h>

#include <scanvdb/render/Kernels.h>

namespace scanvdb::render {

LinearSampler::LinearSampler(const VolumeScene& scene)
    : mScene(&scene), mAcc(scene.grid().getConstAccessor()) {}

LinearSampler::LinearSampler(const LinearSampler& other)
    : mScene(other.mScene), mAcc(other.mScene->grid().getConstAccessor()) {}

float LinearSampler::sample(const openvdb::Vec3d& p) {
    using namespace kernels;
    openvdb::Vec3d t;
    const openvdb::Coord c = cellOf(p, t);
    const double u = t.x(), v = t.y(), w = t.z();
    float b[8];
    const openvdb::Coord origin = leafOrigin(c);
    if (origin != mBlockOrigin) {
        mBlockOrigin = origin;
        mBrick = mScene->marchBrick(c);
        const auto* leaf = mBrick ? nullptr : mAcc.probeConstLeaf(c);
        mLeafData = leaf ? leaf->buffer().data() : nullptr;
        mConstant = false;
        if (!mBrick && !mLeafData) {
            const VolumeScene::Range r = mScene->blockRange(c);
            mConstant = r.min == r.max;
            mConstantValue = r.min;
        }
    }
    // As trilinear() of eight equal corners computes it (v + 0 * u), so that -0 reads as +0.
    if (mConstant)
        return float(double(mConstantValue) + 0.0);
    constexpr int N = VolumeScene::BrickDim;
    // One cache serves both: a block is a leaf, so the leaf origin names the block's brick.
    static_assert(VolumeScene::BlockLog2 == int(Leaf::LOG2DIM), "a range block is one leaf");
    const int last = kLeafDim - 1;
    if (mBrick) {
        // The block's brick holds the far faces too: every cell reads it directly.
        const float* q = mBrick + (inLeaf(c.x()) * N + inLeaf(c.y())) * N + inLeaf(c.z());
        b[0] = q[0];
        b[1] = q[1];
        b[2] = q[N];
        b[3] = q[N + 1];
        b[4] = q[N * N];
        b[5] = q[N * N + 1];
        b[6] = q[N * N + N];
        b[7] = q[N * N + N + 1];
    } else if (mLeafData && inLeaf(c.x()) < last && inLeaf(c.y()) < last && inLeaf(c.z()) < last) {
        // The 2^3 corners lie in the cached leaf: read them straight from its buffer.
        const float* q = mLeafData + leafOffset(c);
        b[0] = q[0];
        b[1] = q[1];
        b[2] = q[kStrideY];
        b[3] = q[kStrideY + 1];
        b[4] = q[kStrideX];
        b[5] = q[kStrideX + 1];
        b[6] = q[kStrideX + kStrideY];
        b[7] = q[kStrideX + kStrideY + 1];
    } else {
        loadBlock(mAcc, c, 2, b);
    }
    return float(trilinear(b, u, v, w));
}

} // namespace scanvdb::render
