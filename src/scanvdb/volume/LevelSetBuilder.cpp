/// @file LevelSetBuilder.cpp
/// @brief levelSetRebuild (volumeToMesh + meshToVolume) in its own file: it is slow to compile.

#include <scanvdb/volume/LevelSetBuilder.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/LevelSetRebuild.h>

#include <algorithm>

namespace scanvdb::volume {

openvdb::math::Transform::Ptr levelSetTransform(const openvdb::math::Transform& densityTransform) {
    if (!densityTransform.isLinear())
        throw Error("transform", "a " + densityTransform.mapType() +
                                     " transform cannot carry a level set (linear maps only)");
    if (densityTransform.hasUniformScale())
        return densityTransform.copy();
    // Keep where index (0,0,0) lands and the directions of the index axes; only the voxel
    // edges change to the smallest one.
    const openvdb::math::Mat4d m = densityTransform.baseMap()->getAffineMap()->getMat4();
    const openvdb::Vec3d vs = densityTransform.voxelSize();
    const double edge = std::min({vs[0], vs[1], vs[2]});
    openvdb::math::Mat4d u = m;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            u(r, c) = m(r, c) * edge / vs[r];
    }
    return openvdb::math::Transform::createLinearTransform(u);
}

openvdb::FloatGrid::Ptr negatedCopy(const openvdb::FloatGrid& grid) {
    openvdb::FloatGrid::Ptr out = grid.deepCopy();
    for (auto it = out->tree().beginValueAll(); it; ++it)
        it.setValue(-*it);
    out->tree().root().setBackground(-grid.background(), /*updateChildNodes=*/false);
    return out;
}

openvdb::FloatGrid::Ptr buildLevelSet(const openvdb::FloatGrid& density,
                                      const LevelSetOptions& options) {
    const openvdb::math::Transform::Ptr xform = levelSetTransform(density.transform());
    const float voxel = float(xform->voxelSize()[0]);
    openvdb::FloatGrid::Ptr ls;
    try {
        ls = openvdb::tools::levelSetRebuild(*negatedCopy(density), -options.iso, options.halfWidth,
                                             options.halfWidth, xform.get());
    } catch (const std::exception& e) {
        throw Error(density.getName(), std::string("level-set rebuild failed: ") + e.what());
    }
    if (!ls)
        ls = openvdb::createLevelSet<openvdb::FloatGrid>(voxel, options.halfWidth);
    ls->setTransform(xform->copy());
    ls->setGridClass(openvdb::GRID_LEVEL_SET);
    ls->setName(options.gridName);
    ls->insertMeta("iso", openvdb::FloatMetadata(options.iso));
    ls->insertMeta("half_width_voxels", openvdb::FloatMetadata(options.halfWidth));
    ls->insertMeta("source_grid", openvdb::StringMetadata(density.getName()));
    return ls;
}

} // namespace scanvdb::volume
