/// Readers: layout rules, natural order, raw and .den headers, and the errors users meet.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/MosaicReader.h>
#include <scanvdb/io/RawReader.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/io/StackReader.h>

#include "support/ImageFixtures.h"
#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

/// Runs @a f and returns the scanvdb::Error message it throws ("" if none).
template <typename F> std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Writes an image of random samples 0..@a maximum, stored as they are in @a type.
void writeRandomImage(const fs::path& p, int w, int h, int channels, OIIO::TypeDesc type,
                      std::mt19937& rng, unsigned maximum) {
    std::vector<unsigned short> px(std::size_t(w) * h * channels);
    for (auto& v : px)
        v = static_cast<unsigned short>(rng() % (maximum + 1));
    const std::vector<unsigned char> bytes(px.begin(), px.end());
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out->open(p.string(), OIIO::ImageSpec(w, h, channels, type)));
    ASSERT_TRUE(type == OIIO::TypeDesc::UINT8 ? out->write_image(type, bytes.data())
                                              : out->write_image(type, px.data()));
    ASSERT_TRUE(out->close());
}

} // namespace

TEST(Readers, NaturalOrder) {
    EXPECT_TRUE(io::naturalLess("s2", "s10"));
    EXPECT_FALSE(io::naturalLess("s10", "s2"));
    EXPECT_TRUE(io::naturalLess("slice_9.png", "slice_10.png"));
    EXPECT_TRUE(io::naturalLess("a1b2", "a1b10"));
    EXPECT_TRUE(io::naturalLess("1", "01")); // equal value: fewer leading zeros first
    EXPECT_FALSE(io::naturalLess("x", "x"));
}

TEST(Readers, MosaicLayoutRules) {
    io::MosaicLayout l;
    l.tileWidth = 256;
    l.tileHeight = 256;
    l.slices = 100;
    const auto r = io::resolveMosaicLayout(l, 2560, 2560, "m.png"); // 100 tiles of 256x256
    EXPECT_EQ(r.columns, 10);
    EXPECT_EQ(r.rows, 10);
    EXPECT_EQ(r.slices, 100);

    io::MosaicLayout g;
    g.columns = 3;
    g.rows = 2;
    g.gutter = 2;
    EXPECT_EQ(io::resolveMosaicLayout(g, 3 * 10 + 2 * 2, 2 * 7 + 2, "m").tileWidth, 10);
    g.rows = 3;
    EXPECT_EQ(io::resolveMosaicLayout(g, 3 * 12, 3 * 9, "m").tileWidth, 10); // trailing gutter
    EXPECT_EQ(io::resolveMosaicLayout(g, 3 * 12, 3 * 9, "m").tileHeight, 7);
    // When both readings fit (the gutter a multiple of the count), no trailing gutter is read.
    g.rows = 2;
    EXPECT_EQ(io::resolveMosaicLayout(g, 3 * 12, 2 * 9, "m").tileHeight, 8);

    l.tileWidth = 300;
    EXPECT_NE(
        errorOf([&] { io::resolveMosaicLayout(l, 2560, 2560, "m.png"); }).find("does not divide"),
        std::string::npos);
    l.tileWidth = 256;
    l.slices = 101;
    EXPECT_NE(
        errorOf([&] { io::resolveMosaicLayout(l, 2560, 2560, "m.png"); }).find("only 100 tiles"),
        std::string::npos);
    io::MosaicLayout none;
    EXPECT_FALSE(errorOf([&] { io::resolveMosaicLayout(none, 10, 10, "m"); }).empty());
}

TEST(Readers, RawChecksSizeAndByteOrder) {
    test::ScratchDir dir("raw");
    const fs::path p = dir / "v.raw";
    {
        std::ofstream out(p, std::ios::binary);
        out << "HDR!";
        // 2x2x1 u16 big-endian: 1, 256, 513, 65535
        const unsigned char bytes[] = {0, 1, 1, 0, 2, 1, 255, 255};
        out.write(reinterpret_cast<const char*>(bytes), sizeof(bytes));
    }
    io::RawLayout layout;
    layout.nx = 2;
    layout.ny = 2;
    layout.nz = 1;
    layout.type = io::SampleType::UInt16;
    layout.endian = io::Endian::Big;
    layout.headerBytes = 4;
    io::RawReader reader(p.string(), layout);
    float v[4];
    reader.readSlices(0, 1, v);
    EXPECT_EQ(v[0], 1.f);
    EXPECT_EQ(v[1], 256.f);
    EXPECT_EQ(v[2], 513.f);
    EXPECT_EQ(v[3], 65535.f);

    layout.nz = 2;
    const std::string e = errorOf([&] { io::RawReader(p.string(), layout); });
    EXPECT_NE(e.find(p.string()), std::string::npos);
    EXPECT_NE(e.find("12 bytes"), std::string::npos) << e;
}

TEST(Readers, DenHeaderOfTheMriHead) {
    const std::string den = "/usr/share/doc/libvolpack1-dev/examples/brainsmall.den";
    if (!fs::exists(den))
        GTEST_SKIP() << den << " missing (scripts/setup.sh installs libvolpack1-dev)";
    const io::RawLayout l = io::readDenHeader(den);
    EXPECT_EQ(l.nx, 128);
    EXPECT_EQ(l.ny, 128);
    EXPECT_EQ(l.nz, 84);
    EXPECT_EQ(l.headerBytes, 62u);
    EXPECT_EQ(fs::file_size(den), 62u + 128u * 128u * 84u);
}

TEST(Readers, DenRefusesOtherFiles) {
    test::ScratchDir dir("den");
    const fs::path p = dir / "x.den";
    std::ofstream(p) << std::string(100, 'x');
    EXPECT_NE(errorOf([&] { io::readDenHeader(p.string()); }).find("not a VolPack"),
              std::string::npos);
}

TEST(Readers, StackRefusesMismatchedSlices) {
    test::ScratchDir dir("stack");
    test::writeGray16(dir / "s1.png", 8, 8, [](int, int) { return uint16_t(1); });
    test::writeGray16(dir / "s2.png", 9, 8, [](int, int) { return uint16_t(1); });
    const std::string e = errorOf([&] {
        io::StackReader(io::listStackFiles({dir.path().string()}), io::ChannelChoice::Auto);
    });
    EXPECT_NE(e.find("s2.png"), std::string::npos) << e;
    EXPECT_NE(e.find("9x8"), std::string::npos) << e;
}

TEST(Readers, TruncatedImageIsAnErrorNotACrash) {
    test::ScratchDir dir("trunc");
    const fs::path good = dir / "m.png", bad = dir / "t.png";
    test::writeGray16(good, 64, 64, [](int x, int y) { return uint16_t(x * 1000 + y); });
    {
        std::ifstream in(good, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::ofstream(bad, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    io::SourceOptions so;
    so.inputs = {bad.string()};
    so.mosaic.tileWidth = 32;
    so.mosaic.tileHeight = 32;
    const std::string e = errorOf([&] {
        auto src = io::openSource(so);
        std::vector<float> buf(src->info().sliceVoxels() * src->info().nz);
        src->readSlices(0, src->info().nz, buf.data());
    });
    EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
}

TEST(Readers, ColourChannelsAndLuma) {
    test::ScratchDir dir("rgb");
    const fs::path p = dir / "c.png";
    {
        const unsigned char rgb[4 * 3] = {10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120};
        auto out = OIIO::ImageOutput::create(p.string());
        OIIO::ImageSpec spec(2, 2, 3, OIIO::TypeDesc::UINT8);
        ASSERT_TRUE(out->open(p.string(), spec) && out->write_image(OIIO::TypeDesc::UINT8, rgb) &&
                    out->close());
    }
    io::ImageFile g(p.string(), io::ChannelChoice::G);
    float v[4];
    g.readRows(0, 2, v);
    EXPECT_EQ(v[0], 20.f);
    EXPECT_EQ(v[3], 110.f);
    io::ImageFile luma(p.string(), io::ChannelChoice::Auto);
    luma.readRows(0, 1, v);
    EXPECT_FLOAT_EQ(v[0], float(0.2126 * 10 + 0.7152 * 20 + 0.0722 * 30));
    EXPECT_NE(errorOf([&] { io::ImageFile(p.string(), io::ChannelChoice::A); }).find("no alpha"),
              std::string::npos);
}

TEST(Readers, RgbDeliversTheThreeSingleChannelReadsAsPlanes) {
    // An RGBA mosaic of 2x2 tiles (8-bit) and a stack of two RGB slices (16-bit) of random
    // pixels: opened for Rgb, each slice is three planes equal to what the R, G and B
    // sources read one channel at a time.
    test::ScratchDir dir("rgbplanes");
    std::mt19937 rng(7);
    auto write = [&](const fs::path& p, int w, int h, int channels, OIIO::TypeDesc type) {
        writeRandomImage(p, w, h, channels, type, rng, type == OIIO::TypeDesc::UINT8 ? 255 : 65535);
    };
    write(dir / "m.png", 10, 6, 4, OIIO::TypeDesc::UINT8);
    fs::create_directories(dir / "stack");
    write(dir / "stack" / "s0.png", 5, 4, 3, OIIO::TypeDesc::UINT16);
    write(dir / "stack" / "s1.png", 5, 4, 3, OIIO::TypeDesc::UINT16);

    io::SourceOptions mosaic;
    mosaic.inputs = {(dir / "m.png").string()};
    mosaic.mosaic.columns = 2;
    mosaic.mosaic.rows = 2;
    io::SourceOptions stack;
    stack.inputs = {(dir / "stack").string()};
    for (io::SourceOptions so : {mosaic, stack}) {
        so.channel = io::ChannelChoice::Rgb;
        auto rgb = io::openSource(so);
        const io::VolumeInfo& info = rgb->info();
        ASSERT_EQ(info.channels, 3);
        const std::size_t n = info.sliceVoxels();
        std::vector<float> planes(3 * n * std::size_t(info.nz));
        rgb->readSlices(0, info.nz, planes.data());
        const io::ChannelChoice one[3] = {io::ChannelChoice::R, io::ChannelChoice::G,
                                          io::ChannelChoice::B};
        for (int c = 0; c < 3; ++c) {
            so.channel = one[c];
            auto single = io::openSource(so);
            ASSERT_EQ(single->info().channels, 1);
            std::vector<float> v(n * std::size_t(info.nz));
            single->readSlices(0, info.nz, v.data());
            for (int k = 0; k < info.nz; ++k)
                for (std::size_t p = 0; p < n; ++p)
                    ASSERT_EQ(planes[(3 * std::size_t(k) + std::size_t(c)) * n + p],
                              v[std::size_t(k) * n + p])
                        << info.format << " channel " << c << " slice " << k << " voxel " << p;
        }
    }
    write(dir / "grey.png", 4, 4, 1, OIIO::TypeDesc::UINT8);
    const std::string e =
        errorOf([&] { io::ImageFile((dir / "grey.png").string(), io::ChannelChoice::Rgb); });
    EXPECT_NE(e.find("holds no colour: it has 1 channel(s)"), std::string::npos) << e;
}

TEST(Readers, ByteSlicesAreTheFloatReadNarrowed) {
    // Random 8-bit RGB slices as a stack (its own byte decode) and as a mosaic (the default
    // narrowing of the float read): each byte read equals the float read of the same source,
    // for Rgb and for one channel; a luma read and a 16-bit scan are refused.
    test::ScratchDir dir("byteslices");
    std::mt19937 rng(11);
    auto write = [&](const fs::path& p, int w, int h, int channels, OIIO::TypeDesc type) {
        writeRandomImage(p, w, h, channels, type, rng, 255); // 0-255 in either type
    };
    fs::create_directories(dir / "stack");
    for (int k = 0; k < 3; ++k)
        write(dir / "stack" / ("s" + std::to_string(k) + ".png"), 7, 5, 3, OIIO::TypeDesc::UINT8);
    write(dir / "m.png", 14, 10, 3, OIIO::TypeDesc::UINT8);
    io::SourceOptions stack;
    stack.inputs = {(dir / "stack").string()};
    io::SourceOptions mosaic;
    mosaic.inputs = {(dir / "m.png").string()};
    mosaic.mosaic.columns = 2;
    mosaic.mosaic.rows = 2;
    for (io::SourceOptions so : {stack, mosaic}) {
        for (io::ChannelChoice channel : {io::ChannelChoice::Rgb, io::ChannelChoice::G}) {
            so.channel = channel;
            auto source = io::openSource(so);
            const io::VolumeInfo& info = source->info();
            ASSERT_EQ(info.type, io::SampleType::UInt8);
            const std::size_t n =
                std::size_t(info.channels) * info.sliceVoxels() * std::size_t(info.nz);
            std::vector<float> floats(n);
            source->readSlices(0, info.nz, floats.data());
            std::vector<std::uint8_t> bytes(n, 0);
            // Two calls, the second from slice 1, as the colour pass reads one at a time.
            source->readByteSlices(0, 1, bytes.data());
            source->readByteSlices(1, info.nz - 1, bytes.data() + n / std::size_t(info.nz));
            std::size_t nonzero = 0;
            for (std::size_t q = 0; q < n; ++q) {
                ASSERT_EQ(float(bytes[q]), floats[q]) << info.format << " sample " << q;
                nonzero += bytes[q] != 0;
            }
            EXPECT_GT(nonzero, n * 9 / 10) << info.format; // random 0-255: 1 in 256 is 0
        }
    }
    std::vector<std::uint8_t> slice(7 * 5);
    for (io::SourceOptions luma : {stack, mosaic}) {
        luma.channel = io::ChannelChoice::Luma;
        EXPECT_THROW(io::openSource(luma)->readByteSlices(0, 1, slice.data()), std::logic_error);
    }
    fs::create_directories(dir / "deep");
    write(dir / "deep" / "s0.png", 7, 5, 1, OIIO::TypeDesc::UINT16);
    io::SourceOptions deep;
    deep.inputs = {(dir / "deep").string()};
    EXPECT_THROW(io::openSource(deep)->readByteSlices(0, 1, slice.data()), std::logic_error);
}

TEST(Readers, MissingFileNamesIt) {
    io::SourceOptions so;
    so.inputs = {"/nonexistent/scan.png"};
    const std::string e = errorOf([&] { io::openSource(so); });
    EXPECT_EQ(e, "/nonexistent/scan.png: no such file");
}
