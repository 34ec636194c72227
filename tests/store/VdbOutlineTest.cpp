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
