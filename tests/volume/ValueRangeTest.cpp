/// volume::scanValues against a plain walk of every value OpenVDB's iterators visit, on a grid
/// with inactive voxels, tiles at two levels and a negative background; and the record
/// stampValueRange() leaves: present exactly when the values read back as measured.

#include <scanvdb/volume/ValueRange.h>

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace scanvdb;

namespace {

/// Leaves with active and inactive values, an inactive leaf-level tile below every other value
/// and an active 128^3 tile above every other value.
openvdb::FloatGrid::Ptr mixedGrid() {
    auto g = openvdb::FloatGrid::create(-3.f);
    auto acc = g->getAccessor();
    for (int i = 0; i < 40; ++i)
        acc.setValue(openvdb::Coord(i, i / 2, 7), 0.25f * float(i) - 2.f);
    acc.setValueOff(openvdb::Coord(3, 3, 3), -7.5f); // inactive, the smallest leaf value
    g->tree().addTile(1, openvdb::Coord(512, 0, 0), -9.f, /*active=*/false);
    g->tree().addTile(2, openvdb::Coord(-4096, 0, 0), 11.f, /*active=*/true);
    return g;
}

/// min and max over the background and every value the all-values iterator visits (every
/// voxel of every leaf, every tile at every level).
std::pair<float, float> walkedRange(const openvdb::FloatGrid& g) {
    float lo = g.background(), hi = g.background();
    for (auto it = g.tree().cbeginValueAll(); it; ++it) {
        lo = std::min(lo, *it);
        hi = std::max(hi, *it);
    }
    return {lo, hi};
}

} // namespace

TEST(ValueRange, ScanValuesIsTheRangeOfEveryValueTheIteratorsVisit) {
    openvdb::initialize();
    const auto g = mixedGrid();
    const volume::ValueScan s = volume::scanValues(*g);
    const auto [lo, hi] = walkedRange(*g);
    EXPECT_TRUE(s.finite);
    EXPECT_EQ(s.min, lo);
    EXPECT_EQ(s.max, hi);
    EXPECT_EQ(s.min, -9.f); // the inactive tile
    EXPECT_EQ(s.max, 11.f); // the active tile

    // Without the tiles, the inactive voxel is the smallest value and the last active voxel
    // the largest.
    auto leavesOnly = openvdb::FloatGrid::create(-3.f);
    leavesOnly->tree().setValueOn(openvdb::Coord(1), 5.f);
    leavesOnly->tree().setValueOff(openvdb::Coord(2), -4.f);
    const volume::ValueScan t = volume::scanValues(*leavesOnly);
    EXPECT_EQ(t.min, -4.f);
    EXPECT_EQ(t.max, 5.f);
    // An empty grid has the background's range.
    const volume::ValueScan e = volume::scanValues(*openvdb::FloatGrid::create(2.5f));
    EXPECT_EQ(e.min, 2.5f);
    EXPECT_EQ(e.max, 2.5f);
    EXPECT_TRUE(e.finite);
}

TEST(ValueRange, NonFiniteValuesAreFoundWhereverTheyAre) {
    openvdb::initialize();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (int where = 0; where < 4; ++where) {
        auto g = mixedGrid();
        if (where == 0)
            g->tree().setValueOff(openvdb::Coord(5, 5, 5), nan); // an inactive voxel
        if (where == 1)
            g->tree().setValueOn(openvdb::Coord(6, 3, 7), -inf);
        if (where == 2)
            g->tree().addTile(1, openvdb::Coord(1024, 0, 0), inf, false);
        if (where == 3)
            g = openvdb::FloatGrid::create(nan);
        const volume::ValueScan s = volume::scanValues(*g);
        EXPECT_FALSE(s.finite) << "case " << where;
        if (where < 3) { // the finite values keep their range
            EXPECT_EQ(s.min, -9.f) << "case " << where;
            EXPECT_EQ(s.max, 11.f) << "case " << where;
        }
    }
}

TEST(ValueRange, TheRecordIsStampedOnlyWhereTheValuesReadBackAsMeasured) {
    openvdb::initialize();
    auto g = mixedGrid();
    volume::stampValueRange(*g);
    const auto r = volume::recordedValueRange(*g);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->min, -9.f);
    EXPECT_EQ(r->max, 11.f);

    // Half floats round the values on write: no record, and the stale one is removed.
    g->setSaveFloatAsHalf(true);
    volume::stampValueRange(*g);
    EXPECT_FALSE(volume::recordedValueRange(*g).has_value());
    EXPECT_EQ(g->getMetadata<openvdb::Vec2SMetadata>(volume::kValueRangeMetaName), nullptr);

    // A NaN anywhere: no record (a reader must look at every value to refuse it).
    auto bad = mixedGrid();
    bad->insertMeta(volume::kValueRangeMetaName, openvdb::Vec2SMetadata(openvdb::Vec2s(0, 1)));
    bad->tree().setValueOff(openvdb::Coord(4, 4, 4), std::numeric_limits<float>::quiet_NaN());
    volume::stampValueRange(*bad);
    EXPECT_EQ(bad->getMetadata<openvdb::Vec2SMetadata>(volume::kValueRangeMetaName), nullptr);

    // Another value type carries none, even one it was given.
    auto colour = openvdb::Vec3SGrid::create();
    colour->insertMeta(volume::kValueRangeMetaName, openvdb::Vec2SMetadata(openvdb::Vec2s(0, 1)));
    volume::stampValueRange(*colour);
    EXPECT_EQ(colour->getMetadata<openvdb::Vec2SMetadata>(volume::kValueRangeMetaName), nullptr);

    // A record that cannot be a range is not one.
    for (const openvdb::Vec2s v :
         {openvdb::Vec2s(2, 1), openvdb::Vec2s(0, std::numeric_limits<float>::infinity()),
          openvdb::Vec2s(std::numeric_limits<float>::quiet_NaN(), 1)}) {
        auto h = openvdb::FloatGrid::create();
        h->insertMeta(volume::kValueRangeMetaName, openvdb::Vec2SMetadata(v));
        EXPECT_FALSE(volume::recordedValueRange(*h).has_value()) << v;
    }
}
