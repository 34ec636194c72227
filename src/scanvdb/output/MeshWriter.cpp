/// @file MeshWriter.cpp
/// @brief OBJ (text) and binary PLY: the two mesh formats every DCC tool imports.

#include <scanvdb/core/FileName.h>
#include <scanvdb/output/MeshWriter.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace scanvdb::output {

namespace {

/// printf into the stream (whose failed writes throw).
template <typename... Args> void print(std::ostream& os, const char* format, Args... args) {
    char line[256];
    const int n = std::snprintf(line, sizeof(line), format, args...);
    os.write(line, std::min<std::streamsize>(n, sizeof(line) - 1));
}

void writeObj(std::ostream& f, const volume::IsoMesh& mesh, const MeshWriteOptions& o) {
    if (!o.comment.empty())
        f << "# " << o.comment << "\n";
    print(f, "# %zu vertices, %zu faces; axes: %s\n", mesh.points.size(), mesh.faceCount(),
          o.zUpToYUp ? "Y-up (x, z, -y of the Z-up world)" : "world (x, y, z)");
    for (const auto& p : mesh.points) {
        const openvdb::Vec3s v = fileCoordinates(p, o);
        print(f, "v %.9g %.9g %.9g\n", double(v[0]), double(v[1]), double(v[2]));
    }
    for (const auto& q : mesh.quads)
        print(f, "f %u %u %u %u\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
    for (const auto& t : mesh.triangles)
        print(f, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
}

template <typename T> void put(std::vector<char>& buf, T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T)); // x86-64 and every target Debian ships: little endian
    buf.insert(buf.end(), bytes, bytes + sizeof(T));
}

void writePly(std::ostream& f, const volume::IsoMesh& mesh, const MeshWriteOptions& o) {
    f << "ply\nformat binary_little_endian 1.0\n";
    if (!o.comment.empty())
        f << "comment " << o.comment << "\n";
    print(f,
          "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n"
          "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
          mesh.points.size(), mesh.faceCount());
    std::vector<char> buf;
    buf.reserve(mesh.points.size() * 12 + mesh.quads.size() * 17 + mesh.triangles.size() * 13);
    for (const auto& p : mesh.points) {
        const openvdb::Vec3s v = fileCoordinates(p, o);
        for (int a = 0; a < 3; ++a)
            put(buf, v[a]);
    }
    for (const auto& q : mesh.quads) {
        put(buf, uint8_t(4));
        for (int a = 0; a < 4; ++a)
            put(buf, int32_t(q[a]));
    }
    for (const auto& t : mesh.triangles) {
        put(buf, uint8_t(3));
        for (int a = 0; a < 3; ++a)
            put(buf, int32_t(t[a]));
    }
    f.write(buf.data(), std::streamsize(buf.size()));
}

} // namespace

MeshFormat meshFormatFromPath(const std::filesystem::path& path) {
    const std::string ext = core::lowerExtension(path);
    if (ext == ".obj")
        return MeshFormat::Obj;
    if (ext == ".ply")
        return MeshFormat::Ply;
    throw Error(path.string(), "unknown mesh format (use .obj or .ply)");
}

openvdb::Vec3s fileCoordinates(const openvdb::Vec3s& world, const MeshWriteOptions& options) {
    return options.zUpToYUp ? openvdb::Vec3s(world[0], world[2], -world[1]) : world;
}

void writeMesh(core::PendingOutput& out, const volume::IsoMesh& mesh,
               const MeshWriteOptions& options) {
    const MeshFormat format = meshFormatFromPath(out.target());
    std::ostream& f = out.open().stream();
    if (format == MeshFormat::Obj)
        writeObj(f, mesh, options);
    else
        writePly(f, mesh, options);
    out.finish();
}

void writeMesh(const std::filesystem::path& path, const volume::IsoMesh& mesh,
               const MeshWriteOptions& options) {
    meshFormatFromPath(path);
    core::OutputSet outputs(options.overwrite);
    writeMesh(outputs.add(path), mesh, options);
    outputs.commit();
}

} // namespace scanvdb::output
