/// The .vdb checks: every file OpenVDB writes passes them (and the walk finds the leaves
/// OpenVDB counts); scanvdb's checksum catches a flipped voxel that no structural check can;
/// and with the checksum out of the way, every single-bit flip of a file's first and last bytes
/// (header, metadata, last leaves) and one bit of every 64th byte between either is refused with
/// scanvdb::Error or reads without another exception or an allocation the file cannot justify.

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbCheck.h>
#include <scanvdb/store/VdbChecksum.h>
#include <scanvdb/store/VdbFile.h>

#include "support/TestSupport.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <mutex>
#include <random>
#include <utility>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

std::vector<unsigned char> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& p, const std::vector<unsigned char>& bytes) {
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

/// A small fog volume: a ball of falling density with a few isolated voxels far away.
openvdb::FloatGrid::Ptr smallFog() {
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto acc = grid->getAccessor();
    for (int x = -6; x <= 6; ++x)
        for (int y = -6; y <= 6; ++y)
            for (int z = -6; z <= 6; ++z) {
                const float r = std::sqrt(float(x * x + y * y + z * z));
                if (r < 6.f)
                    acc.setValueOn(openvdb::Coord(x, y, z), 1.f - r / 6.f);
            }
    acc.setValueOn(openvdb::Coord(300, -40, 9000), 0.5f);
    return grid;
}

std::string readError(const fs::path& p) {
    try {
        store::readVdb(p);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// The error of an outline read (readVdbOutline), or "" when it succeeds.
std::string outlineError(const fs::path& p) {
    try {
        store::readVdbOutline(p);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Changes the UUID recorded in the checksum, so that the checksum no longer applies.
void disableChecksum(std::vector<unsigned char>& bytes) {
    const std::string key = store::kChecksumMetaName;
    auto it = std::search(bytes.begin(), bytes.end(), key.begin(), key.end());
    ASSERT_NE(it, bytes.end());
    const std::size_t value = std::size_t(it - bytes.begin()) + key.size() + 4 + 6 + 4;
    bytes[value] = bytes[value] == 'a' ? 'b' : 'a';
}

} // namespace

TEST(VdbCheck, AcceptsWhatOpenVdbWritesAndCountsItsLeaves) {
    openvdb::initialize();
    test::ScratchDir dir("vdbcheck-accepts");
    auto fog = smallFog();
    auto half = fog->deepCopy();
    half->setName("half");
    half->setSaveFloatAsHalf(true);
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        8.f, openvdb::Vec3f(2, 3, 4), 0.5f);
    sphere->setName("surface");
    auto tiles = openvdb::DoubleGrid::create(1.0);
    tiles->setName("tiles");
    tiles->fill(openvdb::CoordBBox({-100, -100, -100}, {300, 40, 40}), 2.0);
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    auto mask = openvdb::BoolGrid::create(false);
    mask->setName("mask");
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("ints");
    for (int i = 0; i < 40; ++i) {
        vel->tree().setValue(openvdb::Coord(i, 2 * i, -i), openvdb::Vec3s(1.f, float(i), 3.f));
        mask->tree().setValue(openvdb::Coord(-i, i, 5000 + i), i % 2 == 0);
        ints->tree().setValue(openvdb::Coord(100000, i, -100000), i);
    }
    const openvdb::GridPtrVec grids{fog, half, sphere, tiles, vel, mask, ints};
    std::uint64_t leaves = 0;
    for (const auto& g : grids)
        leaves += g->baseTree().leafCount();
    for (auto c : {store::Compression::Blosc, store::Compression::None}) {
        const fs::path p = dir / (c == store::Compression::Blosc ? "blosc.vdb" : "none.vdb");
        store::writeVdb(p, grids, openvdb::MetaMap(), {c, false});
        const store::VdbCheckSummary s = store::checkVdbFile(p);
        EXPECT_EQ(s.grids, grids.size());
        EXPECT_EQ(s.leaves, leaves);
        EXPECT_TRUE(s.checksummed);
        EXPECT_EQ(store::readVdb(p).size(), grids.size());
        // The structure alone: every grid but the bool one (read whole) has its leaf buffers
        // stepped over from its delayed-load tables, and they end exactly at the grid's end.
        const store::VdbCheckSummary q = store::checkVdbFile(p, store::VdbCheckDepth::Structure);
        EXPECT_EQ(q.leaves, leaves);
        EXPECT_EQ(q.gridsSeeked, grids.size() - 1);
        EXPECT_FALSE(q.checksummed);

        // A file written by OpenVDB alone (no scanvdb checksum) passes the structural walk.
        const fs::path plain = dir / ("plain-" + p.filename().string());
        openvdb::io::File(plain.string()).write(grids);
        const store::VdbCheckSummary t = store::checkVdbFile(plain);
        EXPECT_EQ(t.leaves, leaves);
        EXPECT_FALSE(t.checksummed);
        EXPECT_EQ(store::checkVdbFile(plain, store::VdbCheckDepth::Structure).gridsSeeked,
                  grids.size() - 1);
    }
}

TEST(VdbCheck, ChecksumCatchesAFlippedVoxel) {
    openvdb::initialize();
    test::ScratchDir dir("vdbcheck-crc");
    const fs::path p = dir / "fog.vdb", bad = dir / "flipped.vdb";
    store::writeVdb(p, {smallFog()}, openvdb::MetaMap(), {store::Compression::None, false});
    auto bytes = slurp(p);
    // The last leaf's values end the file: flip a bit of one (a structurally valid file).
    bytes[bytes.size() - 40] ^= 0x10;
    spit(bad, bytes);
    const std::string e = readError(bad);
    EXPECT_NE(e.find(bad.string()), std::string::npos) << "not refused: '" << e << "'";
    EXPECT_NE(e.find("checksum"), std::string::npos) << e;
    // With the checksum no longer applying (another writer's UUID) the file reads.
    disableChecksum(bytes);
    spit(bad, bytes);
    EXPECT_EQ(readError(bad), "");
}

TEST(VdbCheck, EveryFlippedBitIsRefusedOrReadsSafely) {
    openvdb::initialize();
    test::ScratchDir dir("vdbcheck-flips");
    std::mt19937 rng(12);
    std::size_t refused = 0, read = 0, refusedStructure = 0;
    for (auto c : {store::Compression::Blosc, store::Compression::None}) {
        const fs::path p = dir / "fog.vdb", bad = dir / "flipped.vdb";
        store::writeVdb(p, {smallFog()}, openvdb::MetaMap(), {c, true});
        auto bytes = slurp(p);
        disableChecksum(bytes);
        for (std::size_t at = 0; at < bytes.size(); ++at) {
            // Every bit of the first 512 bytes (header, file and grid metadata) and of the
            // last 64 (the last leaves), one bit of every 64th byte between (the topology's
            // masks and block sizes, the values).
            const bool all = at < 512 || at + 64 >= bytes.size();
            if (!all && at % 64 != 0)
                continue;
            for (int bit = 0; bit < 8; ++bit) {
                if (!all && bit != int(rng() % 8))
                    continue;
                auto flipped = bytes;
                flipped[at] ^= (1u << bit);
                // The structure alone (what `info` checks of a large file) and the outline read
                // that follows it, which decodes no leaf buffer.
                bool structure = true;
                try {
                    store::checkVdbBytes(flipped.data(), flipped.size(), "flipped.vdb",
                                         store::VdbCheckDepth::Structure);
                } catch (const Error&) {
                    ++refusedStructure;
                    structure = false;
                }
                if (structure) {
                    spit(bad, flipped);
                    const std::string e = outlineError(bad);
                    ASSERT_EQ(e.find("bad_alloc"), std::string::npos)
                        << "byte " << at << " bit " << bit;
                }
                try {
                    store::checkVdbBytes(flipped.data(), flipped.size(), "flipped.vdb");
                } catch (const Error&) {
                    ++refused;
                    continue;
                }
                ASSERT_TRUE(structure) << "byte " << at << " bit " << bit
                                       << ": refused by the structure, accepted whole";
                spit(bad, flipped);
                const std::string e = readError(bad);
                // OpenVDB's own refusals are fine; running out of memory is not.
                ASSERT_EQ(e.find("bad_alloc"), std::string::npos)
                    << "byte " << at << " bit " << bit;
                ++read;
                if (!all)
                    break;
            }
        }
    }
    EXPECT_GT(refused, 0u);
    EXPECT_GT(read, 0u);
    EXPECT_GT(refusedStructure, 0u);
    EXPECT_LT(refusedStructure, refused); // the structure reads fewer bytes
    std::cout << refused << " flips refused by the checks, " << read << " read; "
              << refusedStructure << " refused by the structure alone\n";
}

TEST(VdbCheck, TruncatedFilesAreRefusedNamingThem) {
    openvdb::initialize();
    test::ScratchDir dir("vdbcheck-trunc");
    const fs::path p = dir / "fog.vdb", cut = dir / "cut.vdb";
    store::writeVdb(p, {smallFog()}, openvdb::MetaMap(), {store::Compression::Blosc, false});
    const auto bytes = slurp(p);
    for (std::size_t n = 0; n < bytes.size(); n += 1 + n / 8) {
        spit(cut, std::vector<unsigned char>(bytes.begin(), bytes.begin() + std::ptrdiff_t(n)));
        const std::string e = readError(cut);
        EXPECT_NE(e.find(cut.string()), std::string::npos) << n << " bytes: '" << e << "'";
    }
}

TEST(VdbCheck, BloscBlockSizesMustMatch) {
    // OpenVDB reads a block stored uncompressed (negative size) into its buffer before it
    // compares the size with the buffer's: a size one byte larger writes past the buffer.
    openvdb::initialize();
    test::ScratchDir dir("vdbcheck-blosc");
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("density");
    // Two leaves of one active value each: their 4 value bytes are stored raw.
    grid->tree().setValueOn(openvdb::Coord(1, 2, 3), 0.25f);
    grid->tree().setValueOn(openvdb::Coord(100, 100, 100), 0.5f);
    const fs::path p = dir / "two.vdb", bad = dir / "bad.vdb";
    store::writeVdb(p, {grid}, openvdb::MetaMap(), {store::Compression::Blosc, false});
    auto bytes = slurp(p);
    disableChecksum(bytes);
    // The file ends with leaf 1's Blosc block (size 20: header and the float), then leaf 2's
    // mask, tag and block. Store leaf 1's value raw instead (size -4), as OpenVDB does when
    // Blosc cannot compress, and move the grid's end to match: a file that OpenVDB reads
    // eagerly, but whose delayed-load tables (still sizing the block at 28 bytes) would put
    // leaf 2 where it is not for a delayed-load read, so it is refused.
    const std::size_t at = bytes.size() - (8 + 20) - (64 + 1) - (8 + 20);
    std::int64_t size = 0;
    std::memcpy(&size, &bytes[at], 8);
    ASSERT_EQ(size, 20);
    const float value = 0.25f;
    std::vector<unsigned char> raw(12);
    size = -4;
    std::memcpy(raw.data(), &size, 8);
    std::memcpy(raw.data() + 8, &value, 4);
    bytes.erase(bytes.begin() + std::ptrdiff_t(at), bytes.begin() + std::ptrdiff_t(at + 28));
    bytes.insert(bytes.begin() + std::ptrdiff_t(at), raw.begin(), raw.end());
    const std::int64_t oldEnd = std::int64_t(bytes.size() + 16), newEnd = oldEnd - 16;
    auto end = std::search(bytes.begin(), bytes.end(), reinterpret_cast<const char*>(&oldEnd),
                           reinterpret_cast<const char*>(&oldEnd) + 8);
    ASSERT_NE(end, bytes.end());
    std::memcpy(&*end, &newEnd, 8);
    spit(bad, bytes);
    const std::string tables = readError(bad);
    EXPECT_NE(tables.find("as its delayed-load tables size it"), std::string::npos) << tables;
    EXPECT_NE(outlineError(bad).find("as its delayed-load tables size it"), std::string::npos);
    size = -12; // would read 12 bytes into leaf 1's 4-byte buffer
    std::memcpy(&bytes[at], &size, 8);
    spit(bad, bytes);
    const std::string e = readError(bad);
    EXPECT_NE(e.find("uncompressed block of 12 bytes where 4 belong"), std::string::npos) << e;
}

TEST(VdbCheck, TheChecksumIsZlibsCrcOfEveryByteButItsOwn) {
    // More than two of the steps the sum is split into (kReadBehindStep), with the hole in the
    // second: the parallel sum, combined, against one serial zlib crc32 over the same bytes.
    const std::size_t size = 2 * store::kReadBehindStep + 12345, hole = store::kReadBehindStep + 77,
                      holeLength = 45;
    std::vector<unsigned char> bytes(size);
    std::mt19937 rng(5);
    for (auto& b : bytes)
        b = static_cast<unsigned char>(rng());
    uLong serial = crc32(0L, Z_NULL, 0);
    serial = crc32(serial, bytes.data(), uInt(hole));
    serial = crc32(serial, bytes.data() + hole + holeLength, uInt(size - hole - holeLength));
    char want[9];
    std::snprintf(want, sizeof(want), "%08lx", serial);
    std::vector<std::pair<std::size_t, std::size_t>> told;
    std::mutex m;
    const std::string got =
        store::crcHex(bytes.data(), size, hole, holeLength, [&](std::size_t a, std::size_t b) {
            std::lock_guard<std::mutex> lock(m);
            told.emplace_back(a, b);
        });
    EXPECT_EQ(got, std::string(want));
    // Every byte but the hole was told, once.
    std::sort(told.begin(), told.end());
    std::size_t covered = 0, at = 0;
    for (const auto& [a, b] : told) {
        if (at == hole)
            at += holeLength;
        EXPECT_EQ(a, at);
        covered += b - a;
        at = b;
    }
    EXPECT_EQ(covered, size - holeLength);
}
