/// The outline read (store::readVdbOutline): it finds what an eager read finds about each grid
/// (active voxels, leaves, box, memory) while the kernel brings only a small part of the file
/// into memory, measured as the file's pages in the page cache after the file was evicted
/// from it (mincore), against an eager read of the same file, which brings in all of it.

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/store/VdbFile.h>

#include "support/TestSupport.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <random>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

/// Bytes of @a path now in the page cache.
std::size_t cachedBytes(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    EXPECT_GE(fd, 0);
    struct stat st {};
    ::fstat(fd, &st);
    const std::size_t size = std::size_t(st.st_size), page = std::size_t(::sysconf(_SC_PAGESIZE));
    void* map = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
    EXPECT_NE(map, MAP_FAILED);
    std::vector<unsigned char> resident((size + page - 1) / page);
    EXPECT_EQ(::mincore(map, size, resident.data()), 0);
    std::size_t pages = 0;
    for (unsigned char r : resident)
        pages += r & 1;
    ::munmap(map, size);
    ::close(fd);
    return pages * page;
}

/// Drops @a path's (clean, synced) pages from the page cache.
void evict(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ::fdatasync(fd);
    ASSERT_EQ(::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED), 0);
    ::close(fd);
}

/// Dense leaves of noise (Blosc cannot shrink them), as in a large scan: @a n^3 leaves.
openvdb::FloatGrid::Ptr noiseGrid(int n) {
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    auto acc = grid->getAccessor();
    for (int x = 0; x < 8 * n; ++x)
        for (int y = 0; y < 8 * n; ++y)
            for (int z = 0; z < 8 * n; ++z)
                acc.setValueOn(openvdb::Coord(x, y, z + 4000 * (x / 64)), u(rng));
    return grid;
}

} // namespace

TEST(VdbOutline, ReadsTheTopologyOnlyAndFindsWhatAnEagerReadFinds) {
    openvdb::initialize();
    test::ScratchDir dir("vdb-outline");
    const fs::path p = dir / "noise.vdb";
    auto small = openvdb::FloatGrid::create(1.f);
    small->setName("small");
    small->tree().setValueOn(openvdb::Coord(-5, 6, 7), 2.f);
    store::writeVdb(p, {noiseGrid(24), small}, openvdb::MetaMap(),
                    {store::Compression::Blosc, false});
    const std::size_t fileBytes = std::size_t(fs::file_size(p));
    ASSERT_GT(fileBytes, std::size_t(20) << 20);

    evict(p);
    ASSERT_LT(cachedBytes(p), fileBytes / 100) << "eviction from the page cache failed";
    const store::VdbOutline outline = store::readVdbOutline(p);
    const std::size_t outlineBytes = cachedBytes(p);
    std::cout << "outline read brought " << outlineBytes << " of " << fileBytes
              << " bytes into memory\n";
    EXPECT_LT(outlineBytes, fileBytes / 10);
    EXPECT_EQ(outline.check.gridsSeeked, 2u);
    EXPECT_FALSE(outline.check.checksummed);

    evict(p);
    store::VdbCheckSummary check;
    const openvdb::GridPtrVec eager = store::readVdb(p, &check);
    EXPECT_GT(cachedBytes(p), fileBytes * 9 / 10); // the measure sees a whole read
    EXPECT_TRUE(check.checksummed);

    ASSERT_EQ(outline.grids.size(), eager.size());
    for (std::size_t i = 0; i < eager.size(); ++i) {
        const auto& o = outline.grids[i];
        const auto& e = *eager[i];
        EXPECT_EQ(o.grid->getName(), e.getName());
        EXPECT_EQ(o.grid->valueType(), e.valueType());
        EXPECT_EQ(o.grid->getGridClass(), e.getGridClass());
        EXPECT_EQ(o.grid->transform(), e.transform());
        EXPECT_EQ(o.grid->baseTree().leafCount(), 0u); // no tree: nothing left to decode
        EXPECT_EQ(o.activeVoxels, e.baseTree().activeVoxelCount());
        EXPECT_EQ(o.leaves, e.baseTree().leafCount());
        EXPECT_EQ(o.activeBox, e.evalActiveVoxelBoundingBox());
        EXPECT_EQ(o.memBytes, e.baseTree().memUsage());
    }
    EXPECT_EQ(outline.grids[0].leaves, 24u * 24u * 24u);
}

TEST(VdbOutline, CountsTilesOfEveryLevelAndEveryGridAsOpenVdbDoes) {
    // The counts come from the check's walk of the node masks, not from OpenVDB's tree: compare
    // them with the tree OpenVDB reads, on grids whose active values are tiles of each level
    // (8^3 and 128^3 inside internal nodes, 4096^3 at the root), partial leaves at negative
    // coordinates, other value types, two grids of one name (in an order OpenVDB sorts) and an
    // instance sharing another grid's tree.
    openvdb::initialize();
    test::ScratchDir dir("vdb-outline-tiles");
    const fs::path p = dir / "tiles.vdb";
    auto tiles = openvdb::FloatGrid::create(0.f);
    tiles->setName("tiles");
    tiles->tree().addTile(1, openvdb::Coord(-8, 16, 40), 1.f, true);        // 8^3
    tiles->tree().addTile(2, openvdb::Coord(-256, 128, 0), 2.f, true);      // 128^3
    tiles->tree().addTile(3, openvdb::Coord(4096, -4096, 0), 3.f, true);    // 4096^3 root tile
    tiles->tree().addTile(2, openvdb::Coord(1024, 1024, 1024), 4.f, false); // inactive
    tiles->tree().setValueOn(openvdb::Coord(-3, -77, 5), 5.f);
    tiles->tree().setValueOn(openvdb::Coord(-9, -70, 2), 5.f);
    tiles->tree().setValueOff(openvdb::Coord(500, 500, 500), 6.f); // a leaf with no active voxel
    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("zeta");
    vec->tree().setValueOn(openvdb::Coord(7, 8, 9), openvdb::Vec3s(1, 2, 3));
    vec->tree().addTile(1, openvdb::Coord(64, 0, 0), openvdb::Vec3s(1, 0, 0), true);
    auto mask = openvdb::BoolGrid::create(false);
    mask->setName("mask");
    mask->tree().setValueOn(openvdb::Coord(1, 2, 3), true);
    mask->tree().setValueOn(openvdb::Coord(-100, 2, 3), true);
    auto twinA = openvdb::FloatGrid::create(0.f);
    twinA->setName("twin");
    twinA->tree().setValueOn(openvdb::Coord(0, 0, 0), 1.f);
    auto twinB = openvdb::FloatGrid::create(0.f);
    twinB->setName("twin");
    twinB->tree().setValueOn(openvdb::Coord(100, 0, 0), 1.f);
    twinB->tree().setValueOn(openvdb::Coord(200, 0, 0), 1.f);
    auto instance = tiles->copyGrid(); // shares the tree: written as an instance
    instance->setName("alpha");
    store::writeVdb(p, {vec, tiles, twinA, mask, twinB, instance}, openvdb::MetaMap(),
                    {store::Compression::Blosc, false});

    const store::VdbOutline outline = store::readVdbOutline(p);
    const openvdb::GridPtrVec eager = store::readVdb(p);
    ASSERT_EQ(outline.grids.size(), 6u);
    ASSERT_EQ(outline.grids.size(), eager.size());
    for (std::size_t i = 0; i < eager.size(); ++i) {
        const auto& o = outline.grids[i];
        const auto& e = *eager[i];
        SCOPED_TRACE(e.getName());
        EXPECT_EQ(o.grid->getName(), e.getName());
        EXPECT_EQ(o.grid->valueType(), e.valueType());
        EXPECT_EQ(o.activeVoxels, e.baseTree().activeVoxelCount());
        EXPECT_EQ(o.leaves, e.baseTree().leafCount());
        EXPECT_EQ(o.activeBox, e.evalActiveVoxelBoundingBox());
    }
    // The sums are the tiles' volumes: a check of the comparison itself.
    for (const auto& o : outline.grids)
        if (o.grid->getName() == "tiles" || o.grid->getName() == "alpha") {
            EXPECT_EQ(o.activeVoxels, 512u + 128u * 128u * 128u + 4096ull * 4096ull * 4096ull + 2u);
            EXPECT_EQ(o.activeBox, openvdb::CoordBBox(openvdb::Coord(-256, -4096, 0),
                                                      openvdb::Coord(8191, 255, 4095)));
        }
}
