/// store::readVdbFloatGrid against the eager read: it chooses the grid findFloatGrid() chooses
/// from everything the file holds, and that grid's voxels are the eager read's; another type
/// or a missing name is refused naming the file, and a damaged file as readVdb() refuses it.
/// A file scanvdb wrote records its range, and its leaves are then read only when touched: a
/// render of part of it loads only the leaves its rays reach, and its pictures are the eager
/// read's; a file whose record cannot be trusted is read whole.

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappingFault.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/ValueRange.h>

#include "support/TestGrids.h"
#include "support/TestSupport.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <cstring>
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

/// Leaves of @a g whose buffers are still on disk (delayed loading), and all its leaves.
std::pair<std::size_t, std::size_t> leavesOnDisk(const openvdb::FloatGrid& g) {
    std::size_t out = 0, all = 0;
    for (auto leaf = g.tree().cbeginLeaf(); leaf; ++leaf, ++all)
        out += leaf->buffer().isOutOfCore() ? 1 : 0;
    return {out, all};
}

/// Two Gaussian blobs 600 voxels apart on every axis, with a negative inactive voxel (the
/// smallest value) in the first.
openvdb::FloatGrid::Ptr twoBlobs() {
    auto grid = test::blobAndCopy(600);
    grid->tree().setValueOff(openvdb::Coord(1, 2, 3), -0.25f);
    grid->setName("density");
    return grid;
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
        const auto got = store::readVdbFloatGrid(path, name).grid;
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

TEST(VdbFile, TheLeavesOfAFileThatRecordsItsRangeAreReadWhenTouched) {
    openvdb::initialize();
    test::ScratchDir dir("vdbfile-lazy");
    const auto grid = twoBlobs();
    const auto path = dir / "blobs.vdb";
    store::writeVdb(path, {grid}, openvdb::MetaMap(), store::VdbWriteOptions{});
    EXPECT_EQ(grid->getMetadata<openvdb::Vec2SMetadata>(volume::kValueRangeMetaName),
              nullptr); // the caller's grid as given

    const store::FloatGridRead lazy = store::readVdbFloatGrid(path);
    const volume::ValueScan truth = volume::scanValues(*grid);
    ASSERT_TRUE(lazy.range.has_value());
    EXPECT_EQ(lazy.range->min, truth.min);
    EXPECT_EQ(lazy.range->max, truth.max);
    EXPECT_EQ(truth.min, -0.25f);
    const auto [onDisk, leaves] = leavesOnDisk(*lazy.grid);
    EXPECT_GT(leaves, 8u);
    EXPECT_EQ(onDisk, leaves);

    // The scene takes the recorded range and reads no leaf; a view of the first blob loads
    // its leaves and none of the second's; and the picture is the eager read's, bit for bit.
    const openvdb::FloatGrid::Ptr eager = store::findFloatGrid(store::readVdb(path), "", path);
    EXPECT_FALSE(eager->tree().cbeginLeaf()->buffer().isOutOfCore());
    render::SceneOptions recorded;
    recorded.valueRange = lazy.range;
    const render::VolumeScene lazyScene(lazy.grid, recorded), eagerScene(eager);
    EXPECT_EQ(leavesOnDisk(*lazy.grid).first, leaves);
    EXPECT_EQ(lazyScene.minValue(), eagerScene.minValue());
    EXPECT_EQ(lazyScene.maxValue(), eagerScene.maxValue());
    render::CameraSettings cs;
    cs.width = cs.height = 40;
    cs.azimuthDeg = 30;
    cs.elevationDeg = 20;
    const render::Camera camera(cs, openvdb::BBoxd(openvdb::Vec3d(-0.5), openvdb::Vec3d(24.5)));
    for (render::Mode mode : {render::Mode::Phong, render::Mode::XRay}) {
        render::RenderSettings s;
        s.mode = mode;
        s.iso.iso = 0.4f;
        // The automatic normal also reads a few hundred leaves spread over the grid for its
        // noise estimate (volume/NoiseEstimate.h), here every leaf: a fixed one reads none.
        s.gradient.kind = render::GradientKind::Analytic;
        render::RenderStats lazyStats, eagerStats;
        const render::Film a = render::renderImage(lazyScene, camera, s, &lazyStats);
        const render::Film b = render::renderImage(eagerScene, camera, s, &eagerStats);
        ASSERT_EQ(a.pixelCount(), b.pixelCount());
        EXPECT_EQ(std::memcmp(a.rgba(), b.rgba(), a.pixelCount() * 4 * sizeof(float)), 0)
            << render::kModeNames.name(mode);
        EXPECT_EQ(lazyStats.samples, eagerStats.samples);
        EXPECT_GT(lazyStats.samples, 0u);
    }
    // Asked for all leaves now, with the range still given.
    const store::FloatGridRead now = store::readVdbFloatGrid(path, "", store::LeafLoading::Now);
    ASSERT_TRUE(now.range.has_value());
    EXPECT_EQ(now.range->min, truth.min);
    EXPECT_EQ(leavesOnDisk(*now.grid).first, 0u);
    EXPECT_TRUE(sameVoxels(*now.grid, *grid));
    const std::size_t stillOnDisk = leavesOnDisk(*lazy.grid).first;
    EXPECT_GE(stillOnDisk, leaves / 2); // the second blob's, at least
    EXPECT_LT(stillOnDisk, leaves);
}

TEST(VdbFile, AFileShortenedWhileItsLeavesWaitOnDiskEndsTheRunInOneLine) {
    // OpenVDB decodes a delayed leaf from its own mapping of the file (as a render of a file
    // that records its range does): once another program has cut the file short, that read
    // faults (SIGBUS). The handler names the file and ends the run with exit status 1. The
    // death test forks; the child opens the file with OpenVDB itself, which starts no threads
    // (a forked child must not rely on the parent's thread pool), and the parent checks that
    // the file is left as it was cut.
    openvdb::initialize();
    test::ScratchDir dir("vdbfile-shortened");
    const auto path = dir / "blobs.vdb";
    store::writeVdb(path, {twoBlobs()}, openvdb::MetaMap(), store::VdbWriteOptions{});
    const std::uintmax_t cut = 4096;
    ASSERT_GT(std::filesystem::file_size(path), 4 * cut);
    EXPECT_EXIT(
        {
            core::installMappingFaultReport("prog");
            openvdb::io::File file(path.string());
            file.setCopyMaxBytes(0); // mapped in place, as store::readVdbFloatGrid() opens it
            file.open(/*delayLoad=*/true);
            const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
            file.close();
            if (!grid || !grid->tree().cbeginLeaf()->buffer().isOutOfCore())
                std::_Exit(2); // the leaves were read at once: nothing to fault
            std::filesystem::resize_file(path, cut);
            float sum = 0.f;
            for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf)
                sum += leaf->buffer().data()[0];
            std::_Exit(sum == 12345.f ? 3 : 4); // not reached
        },
        ::testing::ExitedWithCode(1),
        "^prog: .*blobs\\.vdb: the file became shorter while it was being read");
    EXPECT_EQ(std::filesystem::file_size(path), cut);
}

TEST(VdbFile, AFileWhoseRangeCannotBeTrustedIsReadWhole) {
    openvdb::initialize();
    test::ScratchDir dir("vdbfile-eager");
    // Written by OpenVDB itself, as a tool that rewrites the voxels and keeps the metadata
    // would: the record says [0, 1], the values reach 2, and there is no scanvdb checksum.
    auto grid = twoBlobs();
    grid->tree().setValueOn(openvdb::Coord(12), 2.f);
    grid->insertMeta(volume::kValueRangeMetaName, openvdb::Vec2SMetadata(openvdb::Vec2s(0, 1)));
    const auto foreign = dir / "foreign.vdb";
    openvdb::io::File(foreign.string()).write({grid});
    const store::FloatGridRead a = store::readVdbFloatGrid(foreign);
    EXPECT_FALSE(a.range.has_value());
    EXPECT_EQ(leavesOnDisk(*a.grid).first, 0u);
    EXPECT_EQ(render::VolumeScene(a.grid).maxValue(), 2.f);

    // Saved as half floats, the values read back rounded: scanvdb records no range.
    auto half = twoBlobs();
    half->setSaveFloatAsHalf(true);
    const auto halfPath = dir / "half.vdb";
    store::writeVdb(halfPath, {half}, openvdb::MetaMap(), store::VdbWriteOptions{});
    const store::FloatGridRead b = store::readVdbFloatGrid(halfPath);
    EXPECT_FALSE(b.range.has_value());
    EXPECT_EQ(leavesOnDisk(*b.grid).first, 0u);
}
