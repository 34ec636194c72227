/// coarseLevel() against exact truths: full weighting reproduces a linear field exactly, so
/// every coarse voxel whose support lies inside the data must hold the field's value at its
/// own world position (which checks the values and the coarse transform together); a level
/// set's coarse copy stays a signed distance near its surface.

#include <scanvdb/core/Error.h>
#include <scanvdb/volume/CoarseLevel.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {
class CoarseLevelTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

double linear(const Vec3d& w) {
    return 0.3 * w.x() - 0.2 * w.y() + 0.1 * w.z() + 2.0;
}
} // namespace

TEST_F(CoarseLevelTest, LinearFieldIsReproducedAtTheCoarseVoxels) {
    const int n = 48;
    for (int level = 1; level <= 3; ++level) {
        auto fine = analysis::sampleField(linear, Coord(n),
                                          analysis::scaleTranslate({0.5, 1, 2}, {10, 0, -4}));
        fine->setName("density");
        const openvdb::math::Transform::Ptr fineXform = fine->transform().copy();
        auto coarse = volume::coarseLevel(fine, level);
        EXPECT_EQ(coarse->getName(), "density");
        EXPECT_TRUE(fine->empty()) << "the fine tree is taken";
        const Vec3d fineVoxel = fineXform->voxelSize();
        EXPECT_NEAR(coarse->voxelSize().x(), fineVoxel.x() * (1 << level), 1e-12);
        EXPECT_NEAR(coarse->voxelSize().z(), fineVoxel.z() * (1 << level), 1e-12);
        // Full weighting reaches 2^level - 1 fine voxels beyond the coarse centre.
        const int reach = (1 << level) - 1;
        int checked = 0;
        for (auto it = coarse->cbeginValueOn(); it; ++it) {
            const Coord c = it.getCoord();
            const Coord f(c.x() * (1 << level), c.y() * (1 << level), c.z() * (1 << level));
            if (f.x() + reach >= n || f.y() + reach >= n || f.z() + reach >= n ||
                f.x() - reach < 0 || f.y() - reach < 0 || f.z() - reach < 0)
                continue;
            const Vec3d w = coarse->indexToWorld(c);
            EXPECT_NEAR(w.x(), fineXform->indexToWorld(f.asVec3d()).x(), 1e-9);
            ASSERT_NEAR(*it, linear(w), 2e-5) << "level " << level << " at " << c;
            ++checked;
        }
        const int inner = (n - 2 * reach + (1 << level) - 1) >> level;
        EXPECT_GE(checked, inner * inner * inner / 2) << "level " << level;
    }
}

TEST_F(CoarseLevelTest, LevelSetStaysADistanceNearItsSurface) {
    const Vec3d centre(1.5, -2.0, 3.25);
    const double radius = 20.0;
    auto fine =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(radius), centre, 0.5f, 3.f);
    fine->setName("surface");
    auto coarse = volume::coarseLevel(fine, 1);
    EXPECT_EQ(coarse->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_EQ(coarse->getName(), "surface");
    int checked = 0;
    for (auto it = coarse->cbeginValueOn(); it; ++it) {
        if (std::abs(*it) > 1.0f)
            continue;
        const double d = (coarse->indexToWorld(it.getCoord()) - centre).length() - radius;
        ASSERT_NEAR(*it, d, 0.05) << it.getCoord();
        ++checked;
    }
    EXPECT_GT(checked, 1000);
}

TEST_F(CoarseLevelTest, LevelZeroIsTheGridAndOthersAreRefused) {
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(Coord(1, 2, 3), 1.f);
    EXPECT_EQ(volume::coarseLevel(grid, 0), grid);
    for (int level : {-1, volume::kMaxCoarseLevel + 1}) {
        try {
            volume::coarseLevel(grid, level);
            ADD_FAILURE() << "level " << level << " accepted";
        } catch (const ParameterError& e) {
            EXPECT_EQ(e.parameter(), "level");
        }
    }
    EXPECT_EQ(grid->activeVoxelCount(), 1u) << "a refused level leaves the grid alone";
}
