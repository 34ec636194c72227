/// @file IsoMesh.cpp
/// @brief tools::volumeToMesh in its own file: it is slow to compile.

#include <scanvdb/volume/IsoMesh.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/VolumeToMesh.h>

#include <utility>

namespace scanvdb::volume {

IsoMesh extractIsoMesh(const openvdb::FloatGrid& density, float iso, double adaptivity) {
    if (!density.transform().isLinear())
        throw Error(density.getName(),
                    "cannot mesh a grid with a " + density.transform().mapType() + " transform");
    if (!(adaptivity >= 0.0 && adaptivity <= 1.0))
        throw ParameterError("adaptivity", "must lie in [0, 1]");
    IsoMesh mesh;
    try {
        openvdb::tools::volumeToMesh(density, mesh.points, mesh.triangles, mesh.quads, double(iso),
                                     adaptivity);
    } catch (const std::exception& e) {
        throw Error(density.getName(), std::string("meshing failed: ") + e.what());
    }
    for (auto& q : mesh.quads)
        std::swap(q[1], q[3]);
    for (auto& t : mesh.triangles)
        std::swap(t[1], t[2]);
    return mesh;
}

} // namespace scanvdb::volume
