/// @file LevelSetPath.cpp
/// @brief levelSetRebuild and LevelSetRayIntersector, kept in their own file: both are heavy
/// to instantiate.

#include <scanvdb/render/LevelSetPath.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/LevelSetBuilder.h>

#include <openvdb/tools/RayIntersector.h>

#include <cmath>
#include <string>

namespace scanvdb::render {

struct LevelSetPath::Impl {
    using Intersector = openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid>;
    Impl(const openvdb::FloatGrid& levelSet, float iso) : intersector(levelSet, iso) {}
    Intersector intersector;
};

LevelSetPath::LevelSetPath(const VolumeScene& scene, float iso) : mScene(&scene), mIso(iso) {
    const openvdb::FloatGrid& grid = scene.grid();
    if (grid.getGridClass() == openvdb::GRID_LEVEL_SET && !grid.hasUniformVoxels()) {
        throw ParameterError("levelSet",
                             "a level set on non-cubic voxels cannot be traced (OpenVDB's "
                             "LevelSetRayIntersector refuses them); trace the density instead",
                             grid.getName());
    }
    build();
}

LevelSetPath::LevelSetPath(const LevelSetPath& other)
    : mScene(other.mScene), mIso(other.mIso), mLevelSet(other.mLevelSet) {
    if (other.mImpl)
        mImpl = std::make_unique<Impl>(*other.mImpl);
}

LevelSetPath::~LevelSetPath() = default;

void LevelSetPath::setIso(float iso) {
    if (iso == mIso && mLevelSet)
        return;
    mIso = iso;
    build();
}

void LevelSetPath::build() {
    const openvdb::FloatGrid& grid = mScene->grid();
    mImpl.reset();
    if (grid.getGridClass() == openvdb::GRID_LEVEL_SET) {
        // Already a level set (convert --levelset's `surface`, Houdini's SDFs): trace it as it
        // is, at the iso-value (0 by default), which must lie inside its narrow band.
        const float band = std::abs(grid.background());
        if (!(mIso > -band && mIso < band)) {
            throw Error(grid.getName(), "iso-value " + std::to_string(mIso) +
                                            " lies outside the "
                                            "level set's narrow band (-" +
                                            std::to_string(band) + ", " + std::to_string(band) +
                                            ")");
        }
        mLevelSet = mScene->gridPtr();
        if (!mScene->empty()) {
            try {
                mImpl = std::make_unique<Impl>(grid, mIso);
            } catch (const std::exception& e) {
                throw Error(grid.getName(),
                            std::string("level-set intersector refused: ") + e.what());
            }
        }
        return;
    }
    // The same level set `convert --levelset` writes (resampled to cubic voxels when the
    // grid's are not); an iso-value outside the data needs no rebuild to come out empty.
    openvdb::FloatGrid::Ptr ls;
    if (!mScene->empty() && mIso > mScene->minValue() && mIso < mScene->maxValue()) {
        volume::LevelSetOptions options;
        options.iso = mIso;
        ls = volume::buildLevelSet(grid, options);
    } else {
        ls = openvdb::createLevelSet<openvdb::FloatGrid>(grid.voxelSize().x(), 3.0);
        ls->setTransform(volume::levelSetTransform(grid.transform()));
    }
    mLevelSet = ls;
    if (!ls->empty()) {
        try {
            mImpl = std::make_unique<Impl>(*ls, 0.f);
        } catch (const std::exception& e) {
            throw Error(grid.getName(), std::string("level-set intersector refused: ") + e.what());
        }
    }
}

std::optional<IsoHit> LevelSetPath::intersect(const Ray& worldRay, openvdb::Vec3d* worldNormal) {
    if (!mImpl)
        return std::nullopt;
    if (!worldRay.eye().isFinite() || !worldRay.dir().isFinite())
        return std::nullopt;
    const double len2 = worldRay.dir().lengthSqr();
    if (!(len2 > 0.0))
        return std::nullopt;
    openvdb::Vec3d xyz, n;
    bool hit = false;
    try {
        // The (ray, xyz, normal) overload: the (ray, t) one reads a stale t in OpenVDB 10.0.1.
        hit = mImpl->intersector.intersectsWS(worldRay, xyz, n);
    } catch (...) {
        return std::nullopt;
    }
    if (!hit || !xyz.isFinite())
        return std::nullopt;
    IsoHit result;
    result.t = (xyz - worldRay.eye()).dot(worldRay.dir()) / len2;
    result.world = xyz;
    result.index = mLevelSet->transform().worldToIndex(xyz);
    if (worldNormal) {
        const double nl = n.length();
        *worldNormal = nl > 0.0 && std::isfinite(nl) ? n / nl : openvdb::Vec3d(0);
    }
    return result;
}

} // namespace scanvdb::render
