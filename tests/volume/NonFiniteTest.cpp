/// Non-finite values in a grid are found wherever they are (active or inactive voxels, tiles,
/// the background), counted by kind, located at the smallest coordinate, and refused by
/// requireFinite() with one line naming the file.

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/NonFinite.h>

#include <gtest/gtest.h>

#include <limits>

using namespace scanvdb;
using openvdb::Coord;

TEST(NonFinite, FindsEveryKindWhereverItIs) {
    openvdb::initialize();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("density");
    auto& tree = grid->tree();
    for (int i = 0; i < 50; ++i)
        tree.setValueOn(Coord(i, 0, 0), 0.5f);
    tree.setValueOn(Coord(7, 0, 0), nan);          // active voxel
    tree.setValueOff(Coord(3, 1, 0), -inf);        // inactive voxel in a leaf
    tree.addTile(1, Coord(4096, 0, 0), inf, true); // a 16^3... tile of an internal node
    tree.setValueOn(Coord(-20, 5, 5), nan);        // the smallest coordinate
    const volume::NonFiniteReport r = volume::findNonFinite(*grid);
    EXPECT_EQ(r.nan, 2u);
    EXPECT_EQ(r.inf, 2u);
    EXPECT_FALSE(r.background);
    EXPECT_EQ(r.first, Coord(-20, 5, 5));

    const std::string line = volume::describeNonFinite(r, "density");
    EXPECT_NE(line.find("2 NaN and 2 infinite values"), std::string::npos) << line;
    EXPECT_NE(line.find("(-20, 5, 5)"), std::string::npos) << line;
    try {
        volume::requireFinite(*grid, "head.vdb");
        ADD_FAILURE() << "not refused";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).rfind("head.vdb: grid 'density' holds", 0), 0u) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
}

TEST(NonFinite, FiniteGridsPassAndOtherTypesHoldNone) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(1.f);
    grid->fill(openvdb::CoordBBox({0, 0, 0}, {99, 99, 99}), 2.f);
    grid->tree().setValueOn(Coord(500, 500, 500), std::numeric_limits<float>::max());
    EXPECT_EQ(volume::findNonFinite(*grid).count(), 0u);
    EXPECT_NO_THROW(volume::requireFinite(*grid, "ok.vdb"));

    auto background = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f, std::nanf(""), 0.f));
    EXPECT_TRUE(volume::findNonFinite(*background).background);
    EXPECT_THROW(volume::requireFinite(*background, "v.vdb"), Error);

    auto ints = openvdb::Int32Grid::create(0);
    ints->tree().setValueOn(Coord(1, 1, 1), 7);
    EXPECT_EQ(volume::findNonFinite(*ints).count(), 0u);
}
