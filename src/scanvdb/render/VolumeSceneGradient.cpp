/// @file VolumeSceneGradient.cpp
/// @brief The lazily built gradient grid of a VolumeScene, kept apart because instantiating
/// tools::gradient is slow to compile.

#include "scanvdb/render/VolumeScene.h"

#include <openvdb/tools/GridOperators.h>

namespace scanvdb::render {

const openvdb::Vec3SGrid& VolumeScene::gradientGrid() const {
    std::call_once(mGradientOnce, [this] {
        mGradient = openvdb::tools::gradient(*mGrid, /*threaded=*/true);
        mGradient->setTransform(mGrid->transform().copy());
    });
    return *mGradient;
}

} // namespace scanvdb::render
