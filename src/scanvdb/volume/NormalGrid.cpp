/// @file NormalGrid.cpp
/// @brief tools::gradient in its own file: it is slow to compile.

#include <scanvdb/volume/NormalGrid.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/GridOperators.h>
#include <openvdb/tree/LeafManager.h>

#include <cmath>

namespace scanvdb::volume {

openvdb::Vec3SGrid::Ptr buildNormalGrid(const openvdb::FloatGrid& density,
                                        const std::string& name) {
    if (!density.transform().isLinear())
        throw Error(density.getName(), "cannot take gradients through a " +
                                           density.transform().mapType() + " transform");
    openvdb::Vec3SGrid::Ptr normals = openvdb::tools::gradient(density, /*threaded=*/true);
    auto unit = [](openvdb::Vec3s g) {
        const float len = g.length();
        return len > 0.f && std::isfinite(len) ? -g / len : openvdb::Vec3s(0.f);
    };
    openvdb::tree::LeafManager<openvdb::Vec3STree> leaves(normals->tree());
    leaves.foreach ([&](openvdb::Vec3STree::LeafNodeType& leaf, size_t) {
        for (auto it = leaf.beginValueOn(); it; ++it)
            it.setValue(unit(*it));
    });
    for (auto it = normals->tree().beginValueOn(); it; ++it) {
        if (!it.isVoxelValue())
            it.setValue(unit(*it));
    }
    normals->setTransform(density.transform().copy());
    normals->setName(name);
    normals->setGridClass(openvdb::GRID_UNKNOWN);
    normals->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
    normals->insertMeta("source_grid", openvdb::StringMetadata(density.getName()));
    return normals;
}

} // namespace scanvdb::volume
