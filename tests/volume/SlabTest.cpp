/// @file SlabTest.cpp
/// @brief A conversion split into slabs (built apart, each reading only its slices and the
/// halo) merges into the grid of one whole run, voxel for voxel (values, active states, tree
/// shape), for any split; merging refuses holes, duplicates, other splits and other
/// conversions.

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/GridBuilder.h>
#include <scanvdb/volume/Slab.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace scanvdb;
using openvdb::Coord;

namespace {

/// A dense float volume over a VolumeSource, which records the slices it was asked for.
class ArraySource : public io::VolumeSource {
public:
    ArraySource(int nx, int ny, int nz) : mValues(std::size_t(nx) * ny * nz) {
        mInfo.nx = nx;
        mInfo.ny = ny;
        mInfo.nz = nz;
        mInfo.type = io::SampleType::Float;
        mInfo.format = "array";
        // Two blobs over a negative floor, with noise: bands, solid insides and empty air.
        std::mt19937 rng(3);
        std::uniform_real_distribution<float> noise(-0.02f, 0.02f);
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    const double a = std::hypot(i - 10.0, j - 12.0, k - 9.0);
                    const double b = std::hypot(i - 22.0, j - 14.0, k - 27.0);
                    const double v = 1.4 * std::exp(-a * a / 40.0) + std::exp(-b * b / 25.0);
                    mValues[(std::size_t(k) * ny + j) * nx + i] = float(v) - 0.1f + noise(rng);
                }
    }
    const io::VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }
    void readSlices(int k0, int count, float* out) override {
        if (k0 < lowest)
            lowest = k0;
        highest = std::max(highest, k0 + count - 1);
        std::copy_n(mValues.begin() + std::ptrdiff_t(mInfo.sliceVoxels() * k0),
                    mInfo.sliceVoxels() * count, out);
    }
    int lowest = 1 << 30, highest = -1;

private:
    std::vector<float> mValues;
    io::VolumeInfo mInfo;
    std::string mPath = "array";
};

/// Every voxel of the grids' common box (grown by a leaf) agrees in value and state, and the
/// trees have the same shape.
void expectSameGrid(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b,
                    const std::string& what) {
    EXPECT_EQ(a.background(), b.background()) << what;
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount()) << what;
    EXPECT_EQ(a.tree().leafCount(), b.tree().leafCount()) << what;
    EXPECT_EQ(a.tree().activeTileCount(), b.tree().activeTileCount()) << what;
    EXPECT_EQ(a.tree().nonLeafCount(), b.tree().nonLeafCount()) << what;
    openvdb::CoordBBox box = a.evalActiveVoxelBoundingBox();
    box.expand(b.evalActiveVoxelBoundingBox());
    box.expand(8);
    auto ca = a.getConstAccessor();
    auto cb = b.getConstAccessor();
    int wrong = 0;
    for (auto it = box.begin(); it; ++it) {
        const Coord c = *it;
        if (ca.getValue(c) != cb.getValue(c) || ca.isValueOn(c) != cb.isValueOn(c)) {
            if (++wrong < 4)
                ADD_FAILURE() << what << ": voxel " << c << " " << ca.getValue(c) << "/"
                              << ca.isValueOn(c) << " vs " << cb.getValue(c) << "/"
                              << cb.isValueOn(c);
        }
    }
    EXPECT_EQ(wrong, 0) << what;
}

/// The parts of an @a n-way split, each built from a source of its own.
std::vector<volume::SlabPart> buildSlabs(int n, const volume::BuildOptions& options,
                                         const Coord& dims) {
    std::vector<volume::SlabPart> parts;
    for (int k = 0; k < n; ++k) {
        ArraySource source(dims.x(), dims.y(), dims.z());
        volume::BuildOptions o = options;
        o.slices = volume::slabSlices({k, n}, dims.z());
        volume::BuildReport report;
        auto grid = volume::buildGrid(source, o, &report);
        // Only the slab's slices and the band margin and halo beyond them were read.
        const int margin = o.keepsEverything() ? 0 : o.halo + 1;
        EXPECT_EQ(source.lowest, std::max(0, o.slices->begin - margin));
        EXPECT_EQ(source.highest, std::min(dims.z(), o.slices->end + margin) - 1);
        volume::stampSlabMetadata(*grid, {k, n}, *o.slices,
                                  openvdb::Vec3i(dims.x(), dims.y(), dims.z()), report, false);
        parts.push_back({"part" + std::to_string(k) + ".vdb", grid});
    }
    return parts;
}

class SlabTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

} // namespace

TEST_F(SlabTest, SlicesSplitWholeLayers) {
    // 37 slices: 5 layers of 8 (the last of 5 slices).
    EXPECT_EQ(volume::slabSlices({0, 1}, 37).begin, 0);
    EXPECT_EQ(volume::slabSlices({0, 1}, 37).end, 37);
    const volume::SliceRange a = volume::slabSlices({0, 2}, 37);
    const volume::SliceRange b = volume::slabSlices({1, 2}, 37);
    EXPECT_EQ(a.begin, 0);
    EXPECT_EQ(a.end, 16);
    EXPECT_EQ(b.begin, 16);
    EXPECT_EQ(b.end, 37);
    EXPECT_THROW(volume::slabSlices({0, 6}, 37), ParameterError); // finer than the layers
    EXPECT_THROW(volume::slabSlices({2, 2}, 37), ParameterError);
    EXPECT_THROW(volume::slabSlices({-1, 2}, 37), ParameterError);
}

TEST_F(SlabTest, MergedSlabsEqualTheWholeRun) {
    const Coord dims(33, 29, 37);
    struct Case {
        float lower, upper;
        int halo;
    };
    const float inf = std::numeric_limits<float>::infinity();
    for (const Case& c : {Case{-inf, inf, 2}, Case{0.3f, inf, 2}, Case{0.2f, 0.6f, 1},
                          Case{0.25f, 0.5f, 0}, Case{0.1f, 0.9f, 3}}) {
        volume::BuildOptions o;
        o.lower = c.lower;
        o.upper = c.upper;
        o.halo = c.halo;
        o.spacing = {0.5, 0.5, 2.0};
        ArraySource source(dims.x(), dims.y(), dims.z());
        const auto whole = volume::buildGrid(source, o);
        ASSERT_LT(whole->background(), 0.f); // the negative floor: a background to settle
        for (int n : {1, 2, 3, 4, 5}) {
            const std::string what = "band [" + std::to_string(c.lower) + ", " +
                                     std::to_string(c.upper) + "] halo " + std::to_string(c.halo) +
                                     ", " + std::to_string(n) + " slabs";
            auto parts = buildSlabs(n, o, dims);
            std::reverse(parts.begin(), parts.end()); // any order
            const auto merged = volume::mergeSlabs(parts);
            expectSameGrid(*whole, *merged, what);
            EXPECT_EQ(merged->transform(), whole->transform()) << what;
            EXPECT_FALSE(merged->getMetadata<openvdb::Int32Metadata>("slab_index")) << what;
        }
    }
}

TEST_F(SlabTest, APartIsNotTheWhole) {
    // The check above can fail: one slab alone (no finishing, a neighbour missing) differs.
    const Coord dims(33, 29, 37);
    volume::BuildOptions o;
    o.lower = 0.2f;
    o.upper = 0.6f;
    auto parts = buildSlabs(2, o, dims);
    ArraySource source(dims.x(), dims.y(), dims.z());
    const auto whole = volume::buildGrid(source, o);
    EXPECT_NE(parts[0].grid->activeVoxelCount(), whole->activeVoxelCount());
    EXPECT_NE(parts[0].grid->background(), whole->background());
}

TEST_F(SlabTest, MergeRefusesHolesDuplicatesAndOtherSplits) {
    const Coord dims(33, 29, 37);
    volume::BuildOptions o;
    o.lower = 0.3f;
    const auto three = buildSlabs(3, o, dims);
    const auto two = buildSlabs(2, o, dims);
    auto message = [](const std::vector<volume::SlabPart>& parts) {
        try {
            volume::mergeSlabs(parts);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("merged");
    };
    EXPECT_NE(message({three[0], three[2]}).find("slab 1 of 3 (slices 8-23) is missing"),
              std::string::npos);
    EXPECT_NE(message({three[0], three[1], three[1], three[2]}).find("is slab 1 again"),
              std::string::npos);
    EXPECT_NE(message({three[0], three[1], two[1]}).find("of a split into 3"), std::string::npos);

    // Another conversion: another band.
    volume::BuildOptions other = o;
    other.lower = 0.4f;
    auto alien = buildSlabs(3, other, dims);
    auto mine = three;
    for (auto& part : mine) {
        part.grid = part.grid->deepCopy();
        part.grid->insertMeta("band_lower", openvdb::FloatMetadata(0.3f));
    }
    alien[1].grid->insertMeta("band_lower", openvdb::FloatMetadata(0.4f));
    EXPECT_NO_THROW(volume::mergeSlabs(mine));
    EXPECT_NE(message({mine[0], alien[1], mine[2]}).find("another 'band_lower'"),
              std::string::npos);

    // A claimed range that is not the slab's: overlapping slabs.
    auto forged = three;
    forged[1].grid = forged[1].grid->deepCopy();
    forged[1].grid->insertMeta("slab_z_begin", openvdb::Int32Metadata(0));
    EXPECT_NE(message(forged).find("(overlapping slabs)"), std::string::npos);

    // A grid that is no slab.
    ArraySource source(dims.x(), dims.y(), dims.z());
    EXPECT_NE(message({{"whole.vdb", volume::buildGrid(source, o)}}).find("is not a slab"),
              std::string::npos);
    // Other transforms.
    auto moved = three;
    moved[2].grid = moved[2].grid->deepCopy();
    moved[2].grid->setTransform(openvdb::math::Transform::createLinearTransform(2.0));
    EXPECT_NE(message(moved).find("another transform"), std::string::npos);
}
