/// buildColorGrid() against the pixels it was given: RGB stacks and mosaics of random 8- and 16-bit
/// pixels, each voxel's colour the sRGB decode of its own pixel's R, G and B (row 0 of an image is
/// the top, j = ny - 1), active exactly where the density is, inactive voxels black.

#include <scanvdb/volume/ColorGrid.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace scanvdb;
using openvdb::Coord;
namespace fs = std::filesystem;

namespace {

/// The sRGB curve undone, written here from its definition.
double linearOf(double encoded) {
    return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

/// @a mosaic: the slices as the tiles of one row of a mosaic image (a source read front to
/// back), else one file per slice (a stack, whose slices decode in parallel).
void checkStack(OIIO::TypeDesc type, double maximum, bool mosaic = false) {
    constexpr int W = 9, H = 5, Slices = 11; // a second, partial leaf layer along z
    test::ScratchDir dir("colorgrid");
    std::mt19937 rng(21);
    std::vector<std::vector<unsigned short>> pixels(Slices);
    for (int k = 0; k < Slices; ++k) {
        auto& px = pixels[std::size_t(k)];
        px.resize(std::size_t(W) * H * 3);
        for (auto& v : px)
            v = static_cast<unsigned short>(rng() % (unsigned(maximum) + 1));
    }
    auto writeImage = [&](const fs::path& p, int w, const std::vector<unsigned short>& px) {
        auto out = OIIO::ImageOutput::create(p.string());
        ASSERT_TRUE(out->open(p.string(), OIIO::ImageSpec(w, H, 3, type)));
        const std::vector<unsigned char> bytes(px.begin(), px.end());
        ASSERT_TRUE(type == OIIO::TypeDesc::UINT8 ? out->write_image(type, bytes.data())
                                                  : out->write_image(type, px.data()));
        ASSERT_TRUE(out->close());
    };
    if (mosaic) {
        std::vector<unsigned short> tiles(std::size_t(W) * Slices * H * 3);
        for (int k = 0; k < Slices; ++k)
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x)
                    for (int c = 0; c < 3; ++c)
                        tiles[((std::size_t(y) * W * Slices) + std::size_t(k * W + x)) * 3 +
                              std::size_t(c)] =
                            pixels[std::size_t(k)]
                                  [(std::size_t(y) * W + std::size_t(x)) * 3 + std::size_t(c)];
        writeImage(dir / "mosaic.png", W * Slices, tiles);
    } else {
        for (int k = 0; k < Slices; ++k)
            writeImage(dir / ("s" + std::to_string(k) + ".png"), W, pixels[std::size_t(k)]);
    }
    // The density: every voxel of a checkerboard, so some are active and some not.
    openvdb::FloatGrid density(0.f);
    auto acc = density.getAccessor();
    for (int k = 0; k < Slices; ++k)
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i)
                if ((i + j + k) % 2 == 0)
                    acc.setValueOn(Coord(i, j, k), 1.f);

    io::SourceOptions so;
    so.inputs = {mosaic ? (dir / "mosaic.png").string() : dir.path().string()};
    so.mosaic.columns = mosaic ? Slices : 0;
    so.mosaic.rows = mosaic ? 1 : 0;
    so.channel = io::ChannelChoice::Rgb;
    auto rgb = io::openSource(so);
    ASSERT_EQ(rgb->concurrentSlices(), !mosaic);
    ASSERT_EQ(rgb->info().nz, Slices);
    volume::ValueMapping mapping;
    mapping.scale = 1.0 / maximum;
    const openvdb::Vec3SGrid::Ptr color = volume::buildColorGrid(density, *rgb, mapping, true);
    EXPECT_EQ(color->activeVoxelCount(), density.activeVoxelCount());
    auto got = color->getConstAccessor();
    for (int k = 0; k < Slices; ++k)
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                const Coord ijk(i, j, k);
                const openvdb::Vec3s c = got.getValue(ijk);
                ASSERT_EQ(got.isValueOn(ijk), acc.isValueOn(ijk)) << ijk;
                for (int ch = 0; ch < 3; ++ch) {
                    const double stored =
                        pixels[std::size_t(k)]
                              [(std::size_t(H - 1 - j) * W + std::size_t(i)) * 3 + std::size_t(ch)];
                    const double want = acc.isValueOn(ijk) ? linearOf(stored / maximum) : 0.0;
                    ASSERT_NEAR(c[ch], want, 1e-6) << ijk << " channel " << ch;
                }
            }
}

} // namespace

TEST(ColorGrid, EightBitStackGivesEachVoxelItsPixelsLinearColour) {
    checkStack(OIIO::TypeDesc::UINT8, 255.0);
}

TEST(ColorGrid, SixteenBitStackGivesEachVoxelItsPixelsLinearColour) {
    checkStack(OIIO::TypeDesc::UINT16, 65535.0);
}

TEST(ColorGrid, MosaicReadFrontToBackGivesTheSameColours) {
    checkStack(OIIO::TypeDesc::UINT8, 255.0, true);
    checkStack(OIIO::TypeDesc::UINT16, 65535.0, true);
}

TEST(ColorGrid, ASourceNotOpenedForColourIsRefused) {
    test::ScratchDir dir("colorgrid-grey");
    for (int k = 0; k < 2; ++k) {
        const fs::path p = dir / ("s" + std::to_string(k) + ".png");
        auto out = OIIO::ImageOutput::create(p.string());
        ASSERT_TRUE(
            out->open(p.string(), OIIO::ImageSpec(2, 2, 3, OIIO::TypeDesc::UINT8)) &&
            out->write_image(OIIO::TypeDesc::UINT8, std::vector<unsigned char>(12, 9).data()) &&
            out->close());
    }
    io::SourceOptions so;
    so.inputs = {dir.path().string()};
    auto luma = io::openSource(so);
    openvdb::FloatGrid density(0.f);
    density.tree().setValueOn(Coord(0, 0, 0), 1.f);
    try {
        volume::buildColorGrid(density, *luma, volume::ValueMapping{}, true);
        FAIL() << "a one-channel source was taken";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("was not opened for its colour"), std::string::npos)
            << e.what();
    }
}
