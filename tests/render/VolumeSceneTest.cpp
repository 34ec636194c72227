/// @file VolumeSceneTest.cpp
/// @brief VolumeScene's bounds, value range and block ranges against a brute-force scan of
/// the grid's voxels.

#include <scanvdb/analysis/AnalyticScene.h>
#include <scanvdb/core/Error.h>
#include <scanvdb/render/VolumeScene.h>

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {
class VolumeSceneTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};
} // namespace

TEST_F(VolumeSceneTest, BoundsAndRangeOfTheVoxels) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-2.f, 5.f);
    auto grid =
        scanvdb::analysis::sampleField([&](const Vec3d&) { return u(rng); }, Coord(13, 9, 20),
                                       scanvdb::analysis::scaleTranslate({0.5, 1, 2}, {10, 0, -4}));
    float lo = grid->background(), hi = grid->background();
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        lo = std::min(lo, *it);
        hi = std::max(hi, *it);
    }
    const VolumeScene scene(grid);
    EXPECT_EQ(scene.minValue(), lo);
    EXPECT_EQ(scene.maxValue(), hi);
    EXPECT_EQ(scene.indexBounds(), openvdb::CoordBBox(Coord(0), Coord(12, 8, 19)));
    // World box: the voxel cells, half a voxel beyond the centres on each side.
    const openvdb::BBoxd w = scene.worldBounds();
    EXPECT_NEAR(w.min().x(), 10 - 0.25, 1e-12);
    EXPECT_NEAR(w.max().x(), 10 + 12.5 * 0.5, 1e-12);
    EXPECT_NEAR(w.min().z(), -4 - 1.0, 1e-12);
    EXPECT_NEAR(w.max().z(), -4 + 19.5 * 2, 1e-12);
}

TEST_F(VolumeSceneTest, BlockRangesCoverTheirNeighbourhood) {
    // Each block's range must hold every value within one block of it (the apron of any
    // filter evaluated inside), checked against the voxels themselves.
    auto grid = scanvdb::analysis::makeGaussianBlob(6, Vec3d(15.2, 14.7, 16.1), Coord(32));
    const VolumeScene scene(grid);
    auto acc = grid->getConstAccessor();
    for (int bx = 0; bx < 4; ++bx)
        for (int by = 0; by < 4; ++by)
            for (int bz = 0; bz < 4; ++bz) {
                const Coord origin(bx * 8, by * 8, bz * 8);
                const VolumeScene::Range r = scene.blockRange(origin);
                float lo = 1e30f, hi = -1e30f;
                for (int i = -8; i < 16; ++i)
                    for (int j = -8; j < 16; ++j)
                        for (int k = -8; k < 16; ++k) {
                            const float v = acc.getValue(origin.offsetBy(i, j, k));
                            lo = std::min(lo, v);
                            hi = std::max(hi, v);
                        }
                EXPECT_LE(r.min, lo) << origin;
                EXPECT_GE(r.max, hi) << origin;
                // Tight: the range is exactly the neighbourhood's (no slack is added).
                EXPECT_EQ(r.min, lo) << origin;
                EXPECT_EQ(r.max, hi) << origin;
            }
    // Far outside the table: the background's range.
    const VolumeScene::Range far = scene.blockRange(Coord(1000));
    EXPECT_EQ(far.min, grid->background());
    EXPECT_EQ(far.max, grid->background());
}

TEST_F(VolumeSceneTest, EmptyGridHasEmptyBounds) {
    const VolumeScene scene(openvdb::FloatGrid::create(0.f));
    EXPECT_TRUE(scene.empty());
    EXPECT_TRUE(scene.indexBounds().empty());
}

namespace {
/// Range of one block computed directly: its leaf's values, or the value covering it.
VolumeScene::Range rawRange(const openvdb::FloatGrid& grid, const Coord& origin) {
    if (const auto* leaf = grid.tree().probeConstLeaf(origin)) {
        VolumeScene::Range r{leaf->getValue(0), leaf->getValue(0)};
        for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i) {
            r.min = std::min(r.min, leaf->getValue(i));
            r.max = std::max(r.max, leaf->getValue(i));
        }
        return r;
    }
    const float v = grid.tree().getValue(origin);
    return {v, v};
}
} // namespace

TEST_F(VolumeSceneTest, SparseTableEqualsTheNeighbourhoodOfEveryBlock) {
    // Leaves far apart, a 128^3 tile and an 8^3 tile of other values: every block of the
    // table (the active box widened by one block) must read the range of the 27 blocks around
    // it that lie in the table, computed here block by block with no table at all.
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(Coord(3, 5, 7), 2.f);
    grid->tree().setValueOn(Coord(300, 41, 9), -1.f);
    grid->tree().setValueOn(Coord(-20, 100, 60), 0.5f);
    grid->tree().setValueOn(Coord(10, 300, 290), 0.25f);
    // An inactive leaf outside the table, at the corner of a super-block that the table
    // overlaps: its value must not stand for the super-block's blocks in the table.
    grid->tree().setValueOff(Coord(-128, 128, 128), 7.f);
    grid->tree().addTile(2, Coord(128, 0, 0), 4.f, false);
    grid->tree().addTile(1, Coord(64, 64, 64), -3.f, false);
    const VolumeScene scene(grid);
    const openvdb::CoordBBox box = scene.indexBounds();
    const Coord lo = box.min().offsetBy(-8) >> 3, hi = box.max().offsetBy(8) >> 3;
    auto inTable = [&](const Coord& b) { return openvdb::CoordBBox(lo, hi).isInside(b); };
    size_t checked = 0, varying = 0;
    for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
            for (int z = lo.z(); z <= hi.z(); ++z) {
                VolumeScene::Range want{1e30f, -1e30f};
                for (int i = -1; i <= 1; ++i)
                    for (int j = -1; j <= 1; ++j)
                        for (int k = -1; k <= 1; ++k) {
                            const Coord b(x + i, y + j, z + k);
                            if (!inTable(b))
                                continue;
                            const auto r = rawRange(*grid, Coord(b.x() * 8, b.y() * 8, b.z() * 8));
                            want.min = std::min(want.min, r.min);
                            want.max = std::max(want.max, r.max);
                        }
                const Coord origin(x * 8, y * 8, z * 8);
                const VolumeScene::Range got = scene.blockRange(origin);
                ASSERT_EQ(got.min, want.min) << origin;
                ASSERT_EQ(got.max, want.max) << origin;
                // Fine ranges exist exactly where an iso-value could straddle the block.
                ASSERT_EQ(scene.subRanges(origin) != nullptr, want.min < want.max) << origin;
                // The march's one-lookup form gives the same range and fine ranges.
                const VolumeScene::Range* sub = nullptr;
                const VolumeScene::Range both = scene.blockRange(origin, &sub);
                ASSERT_EQ(both.min, got.min) << origin;
                ASSERT_EQ(both.max, got.max) << origin;
                ASSERT_EQ(sub, scene.subRanges(origin)) << origin;
                ++checked;
                varying += want.min < want.max;
            }
    const Coord dim = hi - lo + Coord(1);
    EXPECT_EQ(checked, size_t(dim.x()) * dim.y() * dim.z());
    EXPECT_GT(checked, 50000u); // several super-blocks per axis
    EXPECT_GT(varying, 1000u);
}

TEST_F(VolumeSceneTest, EqualTilesMarkOnlyTheOuterFacesOfTheirSolid) {
    // A solid cube of 8^3 active 128^3 tiles of one value (a small file can hold a huge one):
    // the faces between equal tiles are no boundary, so only the super-blocks near the cube's
    // outer faces are busy. The same cube with the tiles' values in a checkerboard has a
    // boundary at every face, so every super-block is busy, and its table holds more. Either
    // way, each block reads the range of the 27 blocks around it, computed here with no table.
    auto cube = [](bool checkerboard) {
        auto grid = openvdb::FloatGrid::create(0.f);
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k)
                    grid->tree().addTile(2, Coord(i * 128, j * 128, k * 128),
                                         checkerboard && (i + j + k) % 2 ? 2.f : 1.f, true);
        return grid;
    };
    const auto solid = cube(false), checked = cube(true);
    const VolumeScene a(solid), b(checked);
    // 10^3 super-blocks (the table widens the 1024^3 box by a block); the 6^3 inside the
    // solid's outer band are not busy: each busy one holds its chunks' first-use state.
    EXPECT_LT(double(a.tableBytes()), 0.85 * double(b.tableBytes()));
    for (const auto* grid : {&solid, &checked}) {
        const VolumeScene& scene = grid == &solid ? a : b;
        // Blocks along lines across the outer faces and the faces between tiles.
        for (const Coord& line : {Coord(0, 500, 500), Coord(0, 128, 124), Coord(0, 64, 640)})
            for (int x = -8; x <= 1024; x += 8) {
                const Coord origin(x, line.y() & ~7, line.z() & ~7);
                VolumeScene::Range want{1e30f, -1e30f};
                for (int di = -8; di <= 8; di += 8)
                    for (int dj = -8; dj <= 8; dj += 8)
                        for (int dk = -8; dk <= 8; dk += 8) {
                            const auto r = rawRange(**grid, origin.offsetBy(di, dj, dk));
                            want.min = std::min(want.min, r.min);
                            want.max = std::max(want.max, r.max);
                        }
                const VolumeScene::Range got = scene.blockRange(origin);
                ASSERT_EQ(got.min, want.min) << origin << (grid == &solid ? " solid" : " checked");
                ASSERT_EQ(got.max, want.max) << origin << (grid == &solid ? " solid" : " checked");
            }
    }
}

TEST_F(VolumeSceneTest, TablesFollowTheDataNotTheBox) {
    // Three voxels 800 apart: an active box of 1601^3 voxels, 8.1 million blocks. A dense
    // block table would hold at least 12 bytes per block (a range and a slot): 97 MB. The
    // sparse one holds 12 bytes per super-block, the first-use state of the chunks of the
    // super-blocks near the three leaves, and for each chunk read its blocks (12 bytes) and
    // the candidate blocks' fine ranges and bricks.
    auto grid = openvdb::FloatGrid::create(0.f);
    for (int c : {0, 800, 1600})
        grid->tree().setValueOn(Coord(c), 1.f);
    const VolumeScene scene(grid);
    const double blocks = std::pow(1616.0 / 8, 3);
    const double supers = std::pow(1616.0 / 128 + 1, 3);
    constexpr int chunkBlocks = 1 << (3 * VolumeScene::ChunkLog2),
                  chunks = 1 << (3 * (VolumeScene::SuperLog2 - VolumeScene::ChunkLog2));
    const size_t perChunk = chunkBlocks * 12,
                 perCandidate = (VolumeScene::SubCount + 1) * 8 + 9 * 9 * 9 * 4;
    // Each voxel sits at a super-block corner: its leaf's neighbour blocks reach 8 super-blocks
    // (fewer at the table's edge), and 8 chunks; each leaf makes 27 candidate blocks. A
    // chunk's first-use state is a few pointers (64 bytes allowed).
    const double busyBytes = 3 * 8 * (12 + chunks * 64.0);
    const double bound = supers * 12 + busyBytes + 3 * 8 * (perChunk + 64) + 3 * 27 * perCandidate;
    // Nothing is built before a read; reading every block around the three leaves builds
    // their chunks.
    const size_t before = scene.tableBytes();
    EXPECT_LE(double(before), std::pow(std::ceil(1616.0 / 128) + 1, 3) * 12 + busyBytes);
    for (int c : {0, 800, 1600})
        for (int i = -8; i <= 8; i += 8)
            for (int j = -8; j <= 8; j += 8)
                for (int k = -8; k <= 8; k += 8)
                    scene.blockRange(Coord(c + i, c + j, c + k));
    EXPECT_GE(scene.tableBytes(), before + 3 * 8 * perChunk);
    EXPECT_LE(double(scene.tableBytes()), bound);
    EXPECT_LT(double(scene.tableBytes()), blocks * 12 / 50);
}

TEST_F(VolumeSceneTest, TablesAreBuiltWhereReadAndAlikeOnEveryThread) {
    // Random leaves over 4^3 super-blocks: a scene read by many threads at once, in no fixed
    // order, must give every block the range and fine ranges that one thread reading block by
    // block gets, and build the super-blocks it reads, no others.
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> at(0, 511);
    std::uniform_real_distribution<float> v(-1.f, 1.f);
    auto grid = openvdb::FloatGrid::create(0.f);
    for (int n = 0; n < 3000; ++n)
        grid->tree().setValueOn(Coord(at(rng), at(rng), at(rng)), v(rng));
    const VolumeScene serial(grid), parallel(grid);
    const size_t empty = parallel.tableBytes();
    // Only the first super-block (x < 128) read: some bytes, a fraction of the whole.
    for (int x = 0; x < 128; x += 8)
        for (int y = 0; y < 128; y += 8)
            for (int z = 0; z < 128; z += 8)
                parallel.blockRange(Coord(x, y, z));
    const size_t one = parallel.tableBytes() - empty;
    EXPECT_GT(one, 0u);
    std::vector<Coord> blocks;
    for (int x = -8; x < 520; x += 8)
        for (int y = -8; y < 520; y += 8)
            for (int z = -8; z < 520; z += 8)
                blocks.emplace_back(x, y, z);
    std::atomic<size_t> differing{0};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                              const Coord& c = blocks[(i * 104729) % blocks.size()];
                              const VolumeScene::Range* a = nullptr;
                              const VolumeScene::Range ra = parallel.blockRange(c, &a);
                              if (ra.min != 0.f || ra.max != 0.f || a)
                                  (void)parallel.marchBrick(c);
                              differing += ra.min != serial.blockRange(c).min;
                          }
                      });
    for (const Coord& c : blocks) {
        const VolumeScene::Range *a = nullptr, *b = nullptr;
        const VolumeScene::Range ra = parallel.blockRange(c, &a), rb = serial.blockRange(c, &b);
        ASSERT_EQ(ra.min, rb.min) << c;
        ASSERT_EQ(ra.max, rb.max) << c;
        ASSERT_EQ(a == nullptr, b == nullptr) << c;
        for (int s = 0; a && s <= VolumeScene::SubCount; ++s) {
            ASSERT_EQ(a[s].min, b[s].min) << c << " " << s;
            ASSERT_EQ(a[s].max, b[s].max) << c << " " << s;
        }
        const float *ba = parallel.marchBrick(c), *bb = serial.marchBrick(c);
        ASSERT_EQ(ba == nullptr, bb == nullptr) << c;
        for (int n = 0;
             ba && n < VolumeScene::BrickDim * VolumeScene::BrickDim * VolumeScene::BrickDim; ++n)
            ASSERT_EQ(ba[n], bb[n]) << c;
    }
    EXPECT_EQ(differing.load(), 0u);
    EXPECT_EQ(parallel.tableBytes(), serial.tableBytes());
    EXPECT_GT(serial.tableBytes() - empty, 8 * one); // 64 super-blocks, about alike
}

TEST_F(VolumeSceneTest, RefusesBoxesTooSparseOrTooFarOut) {
    // Two voxels 200,000 apart: a dense table of 128^3 super-blocks over their box would take
    // about 46 GB for a grid of two leaves. It is refused at once, naming the grid.
    auto sparse = openvdb::FloatGrid::create(0.f);
    sparse->setName("density");
    sparse->tree().setValueOn(Coord(-100000), 1.f);
    sparse->tree().setValueOn(Coord(100000), 1.f);
    try {
        VolumeScene scene(sparse);
        ADD_FAILURE() << "a two-voxel grid spanning 200,001^3 voxels was accepted";
    } catch (const scanvdb::Error& e) {
        EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("too sparse"), std::string::npos) << e.what();
    }
    // Coordinates near the int range, where the tables' margins would overflow; an inactive
    // leaf counts too (the prefilter reads around every leaf).
    auto far = openvdb::FloatGrid::create(0.f);
    far->tree().setValueOn(Coord(0), 1.f);
    far->tree().setValueOff(Coord((1 << 30) + 8, 0, 0), 2.f);
    EXPECT_THROW(VolumeScene scene(far), scanvdb::Error);
    // Within the limit on both sides: a box nearly 2^31 voxels wide, refused as too sparse
    // with its width right.
    auto wide = openvdb::FloatGrid::create(0.f);
    wide->tree().setValueOn(Coord(-(1 << 30), 0, 0), 1.f);
    wide->tree().setValueOn(Coord((1 << 30) - 8, 0, 0), 1.f);
    try {
        VolumeScene scene(wide);
        ADD_FAILURE() << "a two-voxel grid 2^31 voxels wide was accepted";
    } catch (const scanvdb::Error& e) {
        EXPECT_NE(std::string(e.what()).find("2147483641x1x1"), std::string::npos) << e.what();
    }
    // What the rule keeps: voxels 1600 apart (TablesFollowTheDataNotTheBox) and a lone 4096^3
    // tile, whose box is large but which is all data.
    auto tile = openvdb::FloatGrid::create(0.f);
    tile->tree().addTile(3, Coord(0), 1.f, true);
    const VolumeScene tiled(tile);
    EXPECT_EQ(tiled.indexBounds(), openvdb::CoordBBox(Coord(0), Coord(4095)));
}

TEST_F(VolumeSceneTest, MarchBricksStayWithinTheBudgetAWholeChunkAtATime) {
    // Random voxels over a 160^3 box: 125 chunks of 32^3 voxels, most with blocks that an
    // iso-value can straddle (the ones that get fine ranges and, within the budget, bricks).
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> at(0, 159);
    std::uniform_real_distribution<float> v(0.f, 1.f);
    auto grid = openvdb::FloatGrid::create(0.f);
    for (int n = 0; n < 4000; ++n)
        grid->tree().setValueOn(Coord(at(rng), at(rng), at(rng)), v(rng));
    constexpr int BrickDim = VolumeScene::BrickDim;
    constexpr size_t BrickBytes = size_t(BrickDim) * BrickDim * BrickDim * sizeof(float);
    constexpr int ChunkShift = VolumeScene::ChunkLog2 + VolumeScene::BlockLog2; // voxel -> chunk
    std::vector<Coord> blocks;
    for (int x = -8; x < 168; x += 8)
        for (int y = -8; y < 168; y += 8)
            for (int z = -8; z < 168; z += 8)
                blocks.emplace_back(x, y, z);
    // Per scene: the candidate blocks, those with a brick, and per chunk whether some block
    // has a brick and some candidate has none (a chunk keeps all its bricks or none).
    struct Kept {
        size_t candidates = 0, bricks = 0, splitChunks = 0;
    };
    auto kept = [&](const VolumeScene& scene) {
        Kept k;
        std::map<std::tuple<int, int, int>, std::pair<bool, bool>> chunks;
        auto acc = grid->getConstAccessor();
        for (const Coord& c : blocks) {
            if (!scene.subRanges(c))
                continue;
            ++k.candidates;
            const float* brick = scene.marchBrick(c);
            auto& chunk = chunks[{c.x() >> ChunkShift, c.y() >> ChunkShift, c.z() >> ChunkShift}];
            (brick ? chunk.first : chunk.second) = true;
            if (!brick)
                continue;
            ++k.bricks;
            // A brick holds its block's voxels and the next one above on each axis.
            for (int i = 0; i < BrickDim; ++i)
                for (int j = 0; j < BrickDim; ++j)
                    for (int l = 0; l < BrickDim; ++l)
                        EXPECT_EQ(brick[(i * BrickDim + j) * BrickDim + l],
                                  acc.getValue(c.offsetBy(i, j, l)))
                            << c;
        }
        for (const auto& [origin, has] : chunks)
            k.splitChunks += has.first && has.second;
        return k;
    };

    // The default budget (the floor, on a grid this small) keeps every brick.
    const VolumeScene whole(grid);
    const Kept all = kept(whole);
    ASSERT_GT(all.candidates, 1000u);
    EXPECT_EQ(all.bricks, all.candidates);
    // A third of what they need: whole chunks are kept while they fit, never more bytes than
    // the budget, and the rest march from the leaves. Built from many threads at once too.
    const size_t budget = all.candidates * BrickBytes / 3;
    const VolumeScene serial(grid, SceneOptions{{}, budget, {}});
    const VolumeScene parallel(grid, SceneOptions{{}, budget, {}});
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 16),
                      [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i)
                              (void)parallel.marchBrick(blocks[(i * 7919) % blocks.size()]);
                      });
    for (const VolumeScene* scene : {&serial, &parallel}) {
        const Kept part = kept(*scene);
        EXPECT_EQ(part.candidates, all.candidates);
        EXPECT_LE(part.bricks * BrickBytes, budget);
        // Chunks are a few dozen bricks at most: the budget is filled but for the last one.
        EXPECT_GT(part.bricks * BrickBytes, budget - size_t(64) * BrickBytes);
        EXPECT_EQ(part.splitChunks, 0u);
    }
}
