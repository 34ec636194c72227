/// OBJ and PLY files read back by independent parsers: OBJ holds (x, z, -y) of a Z-up world
/// (what Blender's default OBJ import turns back into (x, y, z)), PLY the world as it is; faces
/// keep their 1-based (OBJ) or 0-based (PLY) indices; outputs are atomic.

#include <scanvdb/core/Error.h>
#include <scanvdb/output/MeshWriter.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

using namespace scanvdb;

namespace {

volume::IsoMesh tetraAndQuad() {
    volume::IsoMesh m;
    m.points = {
        {0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {0.f, 2.f, 0.f}, {0.f, 0.f, 3.f}, {1.5f, -2.25f, 7.f}};
    m.triangles = {{0, 2, 1}, {0, 1, 3}};
    m.quads = {{1, 2, 3, 4}};
    return m;
}

} // namespace

TEST(MeshWriter, ObjIsYUp) {
    test::ScratchDir dir("meshwriter");
    const auto mesh = tetraAndQuad();
    output::MeshWriteOptions o;
    o.zUpToYUp = true;
    output::writeMesh(dir / "m.obj", mesh, o);
    std::ifstream in(dir / "m.obj");
    std::string line;
    std::vector<openvdb::Vec3d> v;
    std::vector<std::vector<int>> f;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string tag;
        s >> tag;
        if (tag == "v") {
            double x, y, z;
            s >> x >> y >> z;
            v.emplace_back(x, y, z);
        } else if (tag == "f") {
            std::vector<int> face;
            int i;
            while (s >> i)
                face.push_back(i);
            f.push_back(face);
        }
    }
    ASSERT_EQ(v.size(), mesh.points.size());
    for (std::size_t n = 0; n < v.size(); ++n) {
        const auto& p = mesh.points[n];
        EXPECT_EQ(v[n], openvdb::Vec3d(p[0], p[2], -p[1])) << n;
    }
    ASSERT_EQ(f.size(), 3u);
    EXPECT_EQ(f[0], (std::vector<int>{2, 3, 4, 5}));
    EXPECT_EQ(f[1], (std::vector<int>{1, 3, 2}));
}

TEST(MeshWriter, PlyIsBinaryWorld) {
    test::ScratchDir dir("meshwriter");
    const auto mesh = tetraAndQuad();
    output::writeMesh(dir / "m.PLY", mesh, {});
    std::ifstream in(dir / "m.PLY", std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t end = data.find("end_header\n");
    ASSERT_NE(end, std::string::npos);
    const std::string header = data.substr(0, end);
    EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(header.find("element vertex 5"), std::string::npos);
    EXPECT_NE(header.find("element face 3"), std::string::npos);
    const char* p = data.data() + end + std::strlen("end_header\n");
    for (const auto& point : mesh.points) {
        float xyz[3];
        std::memcpy(xyz, p, 12);
        p += 12;
        EXPECT_EQ(openvdb::Vec3s(xyz[0], xyz[1], xyz[2]), point);
    }
    ASSERT_EQ(uint8_t(*p), 4);
    int32_t q[4];
    std::memcpy(q, p + 1, 16);
    EXPECT_EQ(q[0], 1);
    EXPECT_EQ(q[3], 4);
    EXPECT_EQ(std::size_t(p + 17 + 2 * 13 - data.data()), data.size());
}

TEST(MeshWriter, RefusesUnknownFormatsAndExistingFiles) {
    test::ScratchDir dir("meshwriter");
    EXPECT_THROW(output::writeMesh(dir / "m.stl", tetraAndQuad(), {}), Error);
    output::writeMesh(dir / "m.obj", tetraAndQuad(), {});
    EXPECT_THROW(output::writeMesh(dir / "m.obj", tetraAndQuad(), {}), Error);
    output::MeshWriteOptions o;
    o.overwrite = true;
    EXPECT_NO_THROW(output::writeMesh(dir / "m.obj", tetraAndQuad(), o));
}
