/// @file GifAssemblyTest.cpp
/// @brief A GIF assembled from numbered frame files (PNG or EXR) holds what the GIF of an
/// animation rendered at once holds: one subimage per frame, each the frame's display-encoded
/// pixels; missing and damaged frames are refused naming the file. (GIF files are compared
/// decoded: the GIF writer leaves unused palette entries as uninitialised bytes.)

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/output/GifAssembly.h>
#include <scanvdb/output/ImageWriter.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

/// Frame @a f: four colour blocks that move with f (few colours, so the GIF palette holds
/// them exactly), one of them half transparent.
render::Film frameFilm(int f, int w = 16, int h = 12) {
    render::Film film(w, h);
    const float levels[4][3] = {
        {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}, {0.f, 0.f, 1.f}, {1.f, 1.f, 0.2f}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            render::PixelSample s;
            const int block = ((x + f) / 4 + y / 6) % 4;
            const float* c = levels[block];
            // One block half transparent, as a background of alpha 0.5 is: the GIF keeps its
            // colour whether it comes straight from the film or from PNG or EXR frames.
            s.rgba = {c[0], c[1], c[2], block == 3 ? 0.5f : 1.f};
            s.hit = true;
            film.set(x, y, s);
        }
    return film;
}

std::string bytesOf(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> frameNames(const std::string& pattern, int n) {
    std::vector<std::string> names;
    for (int i = 0; i < n; ++i)
        names.push_back(output::frameFileName(pattern, i));
    return names;
}

/// Every subimage of a GIF as 8-bit RGB.
std::vector<std::vector<unsigned char>> gifFrames(const fs::path& path) {
    std::vector<std::vector<unsigned char>> frames;
    auto in = OIIO::ImageInput::open(path.string());
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in)
        return frames;
    for (int s = 0; in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<unsigned char> rgb(std::size_t(spec.width) * spec.height * 3);
        EXPECT_TRUE(in->read_image(s, 0, 0, 3, OIIO::TypeDesc::UINT8, rgb.data()));
        frames.push_back(std::move(rgb));
    }
    return frames;
}

void assemble(const fs::path& gif, const std::vector<std::string>& frames, int fps) {
    core::OutputSet outputs(false);
    output::assembleGif(outputs, gif.string(), frames, fps);
    outputs.commit();
}

} // namespace

TEST(GifAssembly, PartsWrittenApartMakeTheGifOfTheWhole) {
    test::ScratchDir dir("gif");
    const int n = 5;
    std::vector<render::Film> films;
    for (int f = 0; f < n; ++f)
        films.push_back(frameFilm(f));
    output::writeAnimation((dir / "whole.gif").string(), films, 8, false);
    for (const char* ext : {"png", "exr"}) {
        const std::string pattern = (dir / (std::string("f_###.") + ext)).string();
        // Two parts: frames 0-1, then 2-4, as `render --only` writes them.
        for (const auto& [first, count] : {std::pair{0, 2}, std::pair{2, 3}}) {
            core::OutputSet outputs(false);
            output::AnimationWriter part(outputs, pattern, count, 8, first);
            for (int f = first; f < first + count; ++f)
                part.add(films[std::size_t(f)]);
            part.finish();
            outputs.commit();
        }
        const fs::path gif = dir / (std::string("from_") + ext + ".gif");
        assemble(gif, frameNames(pattern, n), 8);
        EXPECT_EQ(gifFrames(gif), gifFrames(dir / "whole.gif")) << ext;
    }

    // The GIF holds n subimages, each the frame's display-encoded RGB.
    const auto decoded = gifFrames(dir / "from_png.gif");
    ASSERT_EQ(int(decoded.size()), n);
    for (int f = 0; f < n; ++f) {
        const render::Film& film = films[std::size_t(f)];
        ASSERT_EQ(decoded[std::size_t(f)].size(), film.pixelCount() * 3);
        int wrong = 0;
        for (std::size_t p = 0; p < film.pixelCount(); ++p)
            for (int c = 0; c < 3; ++c)
                wrong += decoded[std::size_t(f)][p * 3 + c] !=
                         output::displayByte(film.rgba()[4 * p + c]);
        EXPECT_EQ(wrong, 0) << "frame " << f;
    }
}

TEST(GifAssembly, MissingDamagedOrMismatchedFramesAreRefused) {
    test::ScratchDir dir("gifbad");
    const std::string pattern = (dir / "f_#.png").string();
    output::writeAnimation(pattern, {frameFilm(0), frameFilm(1)}, 10, false);
    output::writeImage(dir / "small.png", frameFilm(0, 8, 8), false);
    {
        std::ofstream cut(dir / "cut.png", std::ios::binary);
        cut << bytesOf(dir / "f_1.png").substr(0, 200);
    }
    const fs::path gif = dir / "a.gif";
    auto refusal = [&](const std::vector<std::string>& frames) {
        try {
            assemble(gif, frames, 10);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string f0 = (dir / "f_0.png").string();
    EXPECT_NE(refusal({f0, (dir / "none.png").string()}).find("none.png"), std::string::npos);
    EXPECT_NE(refusal({f0, (dir / "cut.png").string()}).find("cut.png"), std::string::npos);
    EXPECT_NE(refusal({f0, (dir / "small.png").string()}).find("small.png: is 8x8"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(gif)); // nothing partial is left
    EXPECT_NE(refusal({}).find("no frames"), std::string::npos);
}
