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

    /// The trilinear interpolant of the grid at index-space point @a p (finite).
    float sample(const openvdb::Vec3d& p);

private:
    const VolumeScene* mScene;
    FloatAccessor mAcc;
    /// The block of the last sample: its march brick, or else its leaf buffer (both null: a
    /// tile or the background there).
    openvdb::Coord mBlockOrigin{std::numeric_limits<int>::max()};
    const float* mBrick = nullptr;
    const float* mLeafData = nullptr;
    /// Neither: the block's widened range is the one value mConstantValue (x-ray and MIP march
    /// through air, where the piecewise read was a fifth of their time).
    bool mConstant = false;
    float mConstantValue = 0.f;
};

} // namespace scanvdb::render
