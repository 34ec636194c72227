/// @file ImageWriterTest.cpp
/// @brief Written images read back through OIIO: values, channels, matrices, subimages, and
/// the refusals (existing file, unwritable place, unknown format).

#include <scanvdb/core/Error.h>
#include <scanvdb/output/ImageWriter.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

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
    for (std::size_t i = 0; i < px.size(); ++i)
        EXPECT_EQ(px[i], film.rgba()[i]);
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
