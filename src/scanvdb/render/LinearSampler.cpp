/// @file LinearSampler.cpp
/// @brief Trilinear samples through a one-block cache of march bricks and leaf buffers.

#include <scanvdb/render/LinearSampler.h>

#include <scanvdb/render/Kernels.h>

namespace scanvdb::render {

LinearSampler::LinearSampler(const VolumeScene& scene)
    : mScene(&scene), mAcc(scene.grid().getConstAccessor()), mRuns(sampleRunPays()) {}

LinearSampler::LinearSampler(const LinearSampler& other)
    : mScene(other.mScene), mAcc(other.mScene->grid().getConstAccessor()), mRuns(other.mRuns) {}

void LinearSampler::enterBlock(const openvdb::Coord& c) {
    // One cache serves both: a block is a leaf, so the leaf origin names the block's brick.
    static_assert(VolumeScene::BlockLog2 == int(kernels::Leaf::LOG2DIM),
                  "a range block is one leaf");
    mBlockOrigin = kernels::leafOrigin(c);
    mBrick = mScene->marchBrick(c);
    const auto* leaf = mBrick ? nullptr : mAcc.probeConstLeaf(c);
    mLeafData = leaf ? leaf->buffer().data() : nullptr;
    mConstant = false;
    if (!mBrick && !mLeafData) {
        const VolumeScene::Range r = mScene->blockRange(c);
        mConstant = r.min == r.max;
        mConstantValue = float(double(r.min) + 0.0);
    }
}

int LinearSampler::sampleBlock(const RaySteps& steps, int first, int end, float* out) {
    const openvdb::Vec3d p = stepPoint(steps, first);
    openvdb::Vec3d t;
    const openvdb::Coord c = kernels::cellOf(p, t);
    if (kernels::leafOrigin(c) != mBlockOrigin)
        enterBlock(c);
    // The block's steps go as one run where it has a brick or one value and runs pay on this
    // CPU. The run computes p as above, so it takes step `first` at least; should it take
    // none, the scalar samples below still make progress.
    if (mRuns && (mBrick || mConstant)) {
        const RunBlock block{
            {mBlockOrigin.x(), mBlockOrigin.y(), mBlockOrigin.z()}, mBrick, mConstantValue};
        if (const int took = render::sampleRun(block, steps, first, end, out))
            return took;
    }
    // One by one while the points stay in this block (a MIP asks block by block).
    out[0] = sample(p);
    int took = 1;
    for (int k = first + 1; k < end; ++k, ++took) {
        const openvdb::Vec3d q = stepPoint(steps, k);
        const openvdb::Coord qc = kernels::cellOf(q, t);
        if (kernels::leafOrigin(qc) != mBlockOrigin)
            break;
        out[took] = sample(q);
    }
    return took;
}

void LinearSampler::sampleRun(const RaySteps& steps, int first, int end, float* out) {
    for (int k = first; k < end;)
        k += sampleBlock(steps, k, end, out + (k - first));
}

float LinearSampler::sampleLeaf(const openvdb::Coord& c, const openvdb::Vec3d& t) {
    using namespace kernels;
    float b[8];
    const int last = kLeafDim - 1;
    if (mLeafData && inLeaf(c.x()) < last && inLeaf(c.y()) < last && inLeaf(c.z()) < last) {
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
    return float(trilinear(b, t.x(), t.y(), t.z()));
}

} // namespace scanvdb::render
