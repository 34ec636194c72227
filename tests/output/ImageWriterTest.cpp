/// @file ImageWriterTest.cpp
/// @brief Written images read back through OIIO: values, channels, matrices, subimages, and
/// the refusals (existing file, unwritable place, unknown format).

#include <scanvdb/core/Error.h>
#include <scanvdb/output/ImageWriter.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

render::Film testFilm(int w = 5, int h = 3) {
    render::Film film(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            render::PixelSample s;
            s.hit = (x + y) % 2 == 0;
            const float k = float((x * 37 + y * 91) % 256) / 255.f;
            s.rgba = {render::srgbToLinear(k), 0.25f * x, 0.5f, s.hit ? 1.f : 0.f};
            s.z = 10.f + x;
            s.p = {float(x), float(y), 1.f};
            s.n = {0.f, 0.f, 1.f};
            film.set(x, y, s);
        }
    }
    return film;
}

std::vector<float> readFloats(const fs::path& path, OIIO::ImageSpec& spec, int subimage = 0) {
    auto in = OIIO::ImageInput::open(path.string());
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in)
        return {};
    if (subimage > 0) {
        EXPECT_TRUE(in->seek_subimage(subimage, 0));
    }
    spec = in->spec();
    std::vector<float> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    EXPECT_TRUE(in->read_image(subimage, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
}

} // namespace

TEST(ImageWriter, ExrKeepsTheFloatsAndMatrices) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = testFilm();
    output::CameraMatrices m;
    for (int i = 0; i < 16; ++i)
        m.worldToCamera[i] = i * 0.5, m.worldToScreen[i] = -i;
    output::writeImage(dir / "a.exr", film, false, &m);
    OIIO::ImageSpec spec;
    const auto px = readFloats(dir / "a.exr", spec);
    ASSERT_EQ(spec.nchannels, 4);
    // EXR's colour is associated with alpha: the film's colour times its alpha (the misses of
    // testFilm() have colour and alpha 0; the hits alpha 1).
    for (std::size_t i = 0; i < px.size(); ++i) {
        const float alpha = film.rgba()[i | 3];
        EXPECT_EQ(px[i], i % 4 == 3 ? alpha : film.rgba()[i] * alpha) << i;
    }
    float w2c[16];
    ASSERT_TRUE(spec.getattribute("worldtocamera", OIIO::TypeMatrix44, w2c));
    EXPECT_FLOAT_EQ(w2c[13], 6.5f); // row 3, column 1: the layout is kept
}

TEST(ImageWriter, PngIsSrgbEncodedBytes) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = testFilm();
    output::writeImage(dir / "a.png", film, false);
    auto in = OIIO::ImageInput::open((dir / "a.png").string());
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    ASSERT_EQ(spec.nchannels, 4);
    std::vector<unsigned char> px(std::size_t(spec.width) * spec.height * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, px.data()));
    // Opaque pixels only: OIIO reads colour premultiplied by alpha.
    for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 5; ++x) {
            if ((x + y) % 2 != 0)
                continue;
            EXPECT_EQ(px[(y * 5 + x) * 4], (x * 37 + y * 91) % 256);
            EXPECT_EQ(px[(y * 5 + x) * 4 + 3], 255);
        }
    }
}

namespace {

/// A PNG read without OpenImageIO or libpng: its header, the zlib stream of its IDAT chunks,
/// and the rows inflated, each still led by its filter type byte.
struct RawPng {
    std::uint32_t width = 0, height = 0;
    int bitDepth = 0, colourType = 0;
    std::vector<unsigned char> zlib, rows;
};

std::uint32_t bigEndian(const unsigned char* p) {
    return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

RawPng parsePng(const std::vector<unsigned char>& file) {
    RawPng png;
    static const unsigned char signature[8] = {137, 'P', 'N', 'G', 13, 10, 26, 10};
    EXPECT_TRUE(file.size() > 8 && std::equal(signature, signature + 8, file.begin()));
    for (std::size_t at = 8; at + 12 <= file.size();) {
        const std::uint32_t length = bigEndian(&file[at]);
        const std::string type(file.begin() + std::ptrdiff_t(at) + 4,
                               file.begin() + std::ptrdiff_t(at) + 8);
        const unsigned char* data = &file[at + 8];
        if (at + 12 + length > file.size())
            break;
        if (type == "IHDR") {
            png.width = bigEndian(data);
            png.height = bigEndian(data + 4);
            png.bitDepth = data[8];
            png.colourType = data[9];
        } else if (type == "IDAT") {
            png.zlib.insert(png.zlib.end(), data, data + length);
        }
        at += 12 + length;
    }
    png.rows.resize(std::size_t(png.height) * (1 + std::size_t(png.width) * 4));
    uLongf size = uLongf(png.rows.size());
    EXPECT_EQ(uncompress(png.rows.data(), &size, png.zlib.data(), uLong(png.zlib.size())), Z_OK);
    EXPECT_EQ(size, png.rows.size());
    return png;
}

/// The PNG row filter type (0 none .. 4 Paeth) of a one-filter libpng PNG_FILTER_* bit.
int filterType(int rowFilter) {
    for (int type = 0; type < 5; ++type)
        if (rowFilter == 0x08 << type)
            return type;
    ADD_FAILURE() << "not a single filter: " << rowFilter;
    return -1;
}

/// zlib's FLEVEL (the header's compression class, 0 fastest .. 3 best) for a level 1-9.
int zlibClass(int level) {
    return level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
}

/// Checks that @a file is an 8-bit RGBA PNG of @a film compressed with @a e: every row uses its
/// filter, the zlib stream its level, and the unfiltered rows are the film's display bytes
/// (colour through the sRGB curve, alpha only clamped and rounded).
void expectPng(const std::vector<unsigned char>& file, const render::Film& film,
               output::PngEncoding e) {
    const RawPng png = parsePng(file);
    ASSERT_EQ(png.width, std::uint32_t(film.width()));
    ASSERT_EQ(png.height, std::uint32_t(film.height()));
    ASSERT_EQ(png.bitDepth, 8);
    ASSERT_EQ(png.colourType, 6); // RGBA
    ASSERT_GE(png.zlib.size(), 2u);
    EXPECT_EQ(png.zlib[1] >> 6, zlibClass(e.zlibLevel));
    const int type = filterType(e.rowFilter);
    ASSERT_TRUE(type == 0 || type == 2) << "this check unfilters None and Up only";
    const std::size_t stride = 1 + std::size_t(film.width()) * 4;
    std::vector<unsigned char> previous(stride - 1, 0), row(stride - 1);
    for (int y = 0; y < film.height(); ++y) {
        const unsigned char* in = &png.rows[std::size_t(y) * stride];
        ASSERT_EQ(in[0], type) << "row " << y;
        for (std::size_t i = 0; i + 1 < stride; ++i)
            row[i] = (unsigned char)(in[1 + i] + (type == 2 ? previous[i] : 0));
        for (int x = 0; x < film.width(); ++x) {
            const float* px = film.rgba(x, y);
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(row[std::size_t(x) * 4 + c], output::displayByte(px[c]))
                    << x << "," << y << " channel " << c;
            const long alpha = std::lround(std::clamp(px[3], 0.f, 1.f) * 255.f);
            ASSERT_EQ(row[std::size_t(x) * 4 + 3], alpha) << x << "," << y;
        }
        previous = row;
    }
}

/// A film with smooth ramps, steps and partial coverage, large enough for zlib to matter.
render::Film rampFilm() {
    render::Film film(67, 41);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            render::PixelSample s;
            s.hit = true;
            s.rgba = {float(x) / 66.f, float((x * y) % 17) / 16.f, y < 20 ? 0.2f : 1.3f,
                      float((x + 3 * y) % 11) / 10.f};
            film.set(x, y, s);
        }
    return film;
}

} // namespace

TEST(ImageWriter, PngFilesAndFramesUseTheirEncodingAndHoldTheDisplayBytes) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = rampFilm();
    output::writeImage(dir / "ramp.png", film, false);
    std::ifstream in(dir / "ramp.png", std::ios::binary);
    const std::vector<unsigned char> file{std::istreambuf_iterator<char>(in), {}};
    expectPng(file, film, output::kPngFileEncoding);
    expectPng(output::encodeImage(film, output::MemoryFormat::Png), film,
              output::kPngFrameEncoding);
}

TEST(ImageWriter, FloatFilesHoldColourAssociatedWithPartialAlpha) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = rampFilm();
    for (const char* name : {"ramp.exr", "ramp.tif"}) {
        output::writeImage(dir / name, film, false);
        OIIO::ImageSpec spec;
        const auto px = readFloats(dir / name, spec);
        ASSERT_EQ(px.size(), film.pixelCount() * 4) << name;
        for (std::size_t i = 0; i < px.size(); ++i) {
            const float alpha = film.rgba()[i | 3];
            ASSERT_EQ(px[i], i % 4 == 3 ? alpha : film.rgba()[i] * alpha) << name << " " << i;
        }
    }
}

TEST(ImageWriter, AovExrHasTheChannels) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = testFilm();
    output::CameraMatrices m;
    m.worldToScreen[0] = 2.0;
    output::writeAovExr(dir / "aov.exr", film, m, false);
    OIIO::ImageSpec spec;
    const auto px = readFloats(dir / "aov.exr", spec);
    // EXR stores channels by name (alphabetically); look each one up.
    auto channel = [&](const std::string& name) {
        const auto it = std::find(spec.channelnames.begin(), spec.channelnames.end(), name);
        EXPECT_NE(it, spec.channelnames.end()) << name;
        return int(it - spec.channelnames.begin());
    };
    ASSERT_EQ(spec.nchannels, 11);
    EXPECT_EQ(channel("A"), spec.alpha_channel);
    EXPECT_EQ(channel("Z"), spec.z_channel);
    float w2s[16];
    ASSERT_TRUE(spec.getattribute("worldtoscreen", OIIO::TypeMatrix44, w2s));
    EXPECT_FLOAT_EQ(w2s[0], 2.f);
    const std::size_t p = (2 * 5 + 4) * 11; // pixel (4, 2)
    EXPECT_FLOAT_EQ(px[p + channel("Z")], 14.f);
    EXPECT_FLOAT_EQ(px[p + channel("P.X")], 4.f);
    EXPECT_FLOAT_EQ(px[p + channel("P.Y")], 2.f);
    EXPECT_FLOAT_EQ(px[p + channel("P.Z")], 1.f);
    EXPECT_FLOAT_EQ(px[p + channel("N.Z")], 1.f);
    EXPECT_FLOAT_EQ(px[p + channel("N.X")], 0.f);
    // A is coverage and the colour is the surface's alone: the film's colour where the ray
    // hit, 0 where it missed, whatever background colour and alpha the film holds there.
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            const float* q = &px[std::size_t(y * film.width() + x) * 11];
            const bool hit = film.hit(x, y);
            EXPECT_EQ(q[channel("A")], hit ? 1.f : 0.f) << x << "," << y;
            for (const char* c : {"R", "G", "B"}) {
                const int i = std::string("RGB").find(c[0]);
                EXPECT_EQ(q[channel(c)], hit ? film.rgba(x, y)[i] : 0.f) << c << x << "," << y;
            }
        }
    }
}

TEST(ImageWriter, AovCoverageIgnoresAnOpaqueBackground) {
    test::ScratchDir dir("imagewriter");
    render::Film film(2, 1);
    render::PixelSample miss; // a miss shaded with an opaque grey background
    miss.rgba = {0.5f, 0.5f, 0.5f, 1.f};
    render::PixelSample hit = miss;
    hit.hit = true;
    hit.rgba = {0.1f, 0.2f, 0.3f, 1.f};
    film.set(0, 0, miss);
    film.set(1, 0, hit);
    output::writeAovExr(dir / "aov.exr", film, output::CameraMatrices{}, false);
    OIIO::ImageSpec spec;
    const auto px = readFloats(dir / "aov.exr", spec);
    ASSERT_EQ(px.size(), 22u);
    const int a = spec.alpha_channel;
    EXPECT_EQ(px[std::size_t(a)], 0.f);
    EXPECT_EQ(px[11 + std::size_t(a)], 1.f);
}

TEST(ImageWriter, AnimatedGifAndNumberedFrames) {
    test::ScratchDir dir("imagewriter");
    std::vector<render::Film> frames{testFilm(), testFilm(), testFilm()};
    output::writeAnimation((dir / "a.gif").string(), frames, 12, false);
    auto in = OIIO::ImageInput::open((dir / "a.gif").string());
    ASSERT_TRUE(in);
    int subimages = 0;
    while (in->seek_subimage(subimages, 0))
        ++subimages;
    EXPECT_EQ(subimages, 3);

    EXPECT_EQ(output::frameFileName("f_###.png", 7), "f_007.png");
    EXPECT_EQ(output::frameFileName("f_#.png", 12), "f_12.png");
    output::writeAnimation((dir / "f_##.png").string(), frames, 12, false);
    for (const char* name : {"f_00.png", "f_01.png", "f_02.png"})
        EXPECT_TRUE(fs::exists(dir / name));
    EXPECT_FALSE(fs::exists(dir / "f_03.png"));
}

TEST(ImageWriter, RefusalsLeaveFilesAlone) {
    test::ScratchDir dir("imagewriter");
    const render::Film film = testFilm();
    { std::ofstream(dir / "old.png") << "keep"; }
    EXPECT_THROW(output::writeImage(dir / "old.png", film, false), Error);
    std::ifstream in(dir / "old.png");
    std::string text;
    in >> text;
    EXPECT_EQ(text, "keep");
    EXPECT_NO_THROW(output::writeImage(dir / "old.png", film, true));

    EXPECT_THROW(output::writeImage(dir / "nodir" / "a.png", film, false), Error);
    EXPECT_THROW(output::writeImage(dir / "a.xyz", film, false), Error);
    EXPECT_FALSE(fs::exists(dir / "a.xyz"));
    EXPECT_THROW(output::writeAovExr(dir / "aov.png", film, {}, false), Error);
    // A refused frame in a sequence writes none of them.
    std::vector<render::Film> frames{film, film, film};
    { std::ofstream(dir / "s_1.png") << "x"; }
    EXPECT_THROW(output::writeAnimation((dir / "s_#.png").string(), frames, 10, false), Error);
    EXPECT_FALSE(fs::exists(dir / "s_0.png"));
    // Only temporary-free directories remain: nothing half-written.
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

/// OpenImageIO 2.4's GIF writer crashes on large frames (4097x4097 wrote, 4096x4200
/// crashed): the largest frame allowed, 4096x4096, with as many colours as a palette can
/// be asked for, is written and reads back whole; one row more is refused before any byte.
TEST(ImageWriter, GifFramesHoldAtMost4096x4096AndJpegSides65500) {
    test::ScratchDir dir("gifsize");
    const int n = 4096;
    render::Film film(n, n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            render::PixelSample s;
            s.rgba = {float(x % 256) / 255.f, float(y % 256) / 255.f, float((x ^ y) % 256) / 255.f,
                      1.f};
            s.hit = true;
            film.set(x, y, s);
        }
    output::writeImage(dir / "max.gif", film, false);
    auto in = OIIO::ImageInput::open((dir / "max.gif").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, n);
    EXPECT_EQ(in->spec().height, n);
    in->close();

    EXPECT_NO_THROW(output::requireImageSize(dir / "a.gif", n, n));
    EXPECT_THROW(output::requireImageSize(dir / "a.gif", n, n + 1), Error);
    EXPECT_THROW(output::requireImageSize(dir / "f_##.GIF", n + 1, n), Error);
    EXPECT_NO_THROW(output::requireImageSize(dir / "a.png", n + 1, n));
    EXPECT_NO_THROW(output::requireImageSize(dir / "a.jpg", 65500, 1));
    EXPECT_THROW(output::requireImageSize(dir / "a.jpg", 1, 65501), Error);
    try {
        output::writeImage(dir / "over.gif", render::Film(n, n + 1), false);
        ADD_FAILURE() << "a 4096x4097 GIF was not refused";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("over.gif"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "over.gif"));
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().filename().string().find("scanvdb-tmp"), std::string::npos);
}
