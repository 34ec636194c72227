#pragma once

/// @file LevelSetPath.h
/// @brief The level-set comparison path: OpenVDB's own route to an iso-surface, the narrow-band
/// level set of volume::buildLevelSet() (the one `convert --levelset` writes) intersected with
/// tools::LevelSetRayIntersector, to compare against IsoIntersector.
///
/// The level set is the one iso-dependent structure in the renderer: it is built per iso-value
/// and cached in the object (setIso() rebuilds only when the value changes).
///
/// Threading: build one LevelSetPath, then copy it once per thread. Copies share the level set
/// (read-only) and each owns its LevelSetRayIntersector (which holds accessors).

#include <scanvdb/render/IsoIntersector.h>
#include <scanvdb/render/VolumeScene.h>

#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>

#include <memory>
#include <optional>

namespace scanvdb::render {

/// @warning Not thread-safe: copy one per thread (copies share the level set).
class LevelSetPath {
public:
    using Ray = openvdb::math::Ray<double>;

    /// Throws scanvdb::Error when the rebuild fails. An iso-value outside the data gives an
    /// empty level set, which every ray misses. Non-cubic voxels are resampled to cubic ones
    /// (see volume::levelSetTransform()). A scene whose grid is itself a level set (class
    /// level set) is traced as it is, at @a iso, which must then lie inside its narrow band,
    /// and on cubic voxels (LevelSetRayIntersector refuses others): else Error.
    LevelSetPath(const VolumeScene& scene, float iso);
    LevelSetPath(const LevelSetPath& other);
    LevelSetPath& operator=(const LevelSetPath&) = delete;
    ~LevelSetPath();

    float iso() const { return mIso; }
    /// Rebuilds the level set if @a iso differs from the cached one (affects this object only;
    /// copies made earlier keep theirs).
    void setIso(float iso);
    /// The narrow-band level set: negative inside (density above iso), in world units; for a
    /// level-set scene, the scene's grid.
    const openvdb::FloatGrid& levelSet() const { return *mLevelSet; }

    /// First zero crossing of the level set along @a worldRay (t = world distance along a
    /// normalised direction, computed from the returned world point), and its world normal
    /// (the trilinear analytic gradient, as LevelSetRayIntersector gives it). Never throws.
    std::optional<IsoHit> intersect(const Ray& worldRay, openvdb::Vec3d* worldNormal = nullptr);

private:
    struct Impl;
    void build();

    const VolumeScene* mScene;
    float mIso;
    std::shared_ptr<const openvdb::FloatGrid> mLevelSet;
    std::unique_ptr<Impl> mImpl;
};

} // namespace scanvdb::render
