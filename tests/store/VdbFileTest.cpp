/// store::readVdbFloatGrid against the eager read: it chooses the grid findFloatGrid() chooses
/// from everything the file holds, and that grid's voxels are the eager read's; another type
/// or a missing name is refused naming the file, and a damaged file as readVdb() refuses it.

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbFile.h>

#include "support/TestSupport.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <fstream>

using namespace scanvdb;

namespace {

openvdb::FloatGrid::Ptr floatGrid(const std::string& name, float value, int n) {
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName(name);
    for (int i = 0; i < n; ++i)
        g->tree().setValueOn(openvdb::Coord(i, 2 * i, 3 * i), value + float(i));
    return g;
}

bool sameVoxels(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b) {
    if (a.activeVoxelCount() != b.activeVoxelCount())
        return false;
    auto acc = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it)
        if (!acc.isValueOn(it.getCoord()) || acc.getValue(it.getCoord()) != *it)
            return false;
    return true;
}

} // namespace

TEST(VdbFile, ReadsOnlyTheFloatGridFindFloatGridChooses) {
    openvdb::initialize();
    test::ScratchDir dir("vdbfile");
    auto color = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    color->setName("color");
    color->tree().setValueOn(openvdb::Coord(1), openvdb::Vec3s(1, 0, 0));
    const openvdb::GridPtrVec grids{color, floatGrid("other", 5.f, 40),
                                    floatGrid("density", 1.f, 30)};
    const auto path = dir / "three.vdb";
    store::writeVdb(path, grids, openvdb::MetaMap(), store::VdbWriteOptions{});

    const openvdb::GridPtrVec eager = store::readVdb(path);
    for (const std::string name : {"", "density", "other"}) {
        const auto want = store::findFloatGrid(eager, name, path);
        const auto got = store::readVdbFloatGrid(path, name);
        EXPECT_EQ(got->getName(), want->getName()) << "name '" << name << "'";
        EXPECT_TRUE(sameVoxels(*got, *want)) << "name '" << name << "'";
        EXPECT_EQ(got->transform(), want->transform());
    }
    for (const std::string name : {"color", "missing"}) {
        try {
            store::readVdbFloatGrid(path, name);
            ADD_FAILURE() << "grid '" << name << "' accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        }
    }
    // A truncated copy is refused before anything is read.
    const auto cut = dir / "cut.vdb";
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_THROW(store::readVdbFloatGrid(cut), Error);
}
