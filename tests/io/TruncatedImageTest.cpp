/// Truncated image data is an error naming the file, never a slice silently filled with zeros:
/// OIIO's TIFF and JPEG readers return success for a file cut short and say so only through
/// their error state. Each case writes a whole image, checks that it reads back exactly, then
/// cuts a copy and checks that reading the copy throws naming it.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/StackReader.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

constexpr int kSize = 96;

/// A pattern with no zero pixel, so rows a reader filled with zeros cannot pass for data.
uint8_t pattern(int x, int y) {
    return uint8_t(1 + (x * 7 + y * 13) % 250);
}

void writeGray8(const fs::path& path) {
    std::vector<uint8_t> px(std::size_t(kSize) * kSize);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
            px[std::size_t(y) * kSize + x] = pattern(x, y);
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out) << path;
    OIIO::ImageSpec spec(kSize, kSize, 1, OIIO::TypeDesc::UINT8);
    if (path.extension() == ".jpg")
        spec.attribute("CompressionQuality", 100);
    ASSERT_TRUE(out->open(path.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    ASSERT_TRUE(out->close());
}

/// Copies the first @a num / @a den of @a from to @a to.
void cutCopy(const fs::path& from, const fs::path& to, int num, int den) {
    std::ifstream in(from, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(to, std::ios::binary) << bytes.substr(0, bytes.size() * num / den);
}

/// Reads the whole image; returns the scanvdb::Error message, "" when it read.
std::string readAll(const fs::path& path, std::vector<float>& pixels) {
    try {
        io::ImageFile image(path.string(), io::ChannelChoice::Auto);
        pixels.assign(std::size_t(image.width()) * image.height(), 0.f);
        image.readRows(0, image.height(), pixels.data());
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

class TruncatedImage : public ::testing::TestWithParam<const char*> {};

} // namespace

TEST_P(TruncatedImage, HalfAFileIsAnErrorNamingIt) {
    test::ScratchDir dir("truncated-image");
    const fs::path whole = dir / (std::string("whole") + GetParam());
    const fs::path half = dir / (std::string("half") + GetParam());
    writeGray8(whole);
    std::vector<float> px;
    ASSERT_EQ(readAll(whole, px), "");
    // The independent truth for the whole file: the pattern (JPEG within its loss).
    const float tolerance = fs::path(whole).extension() == ".jpg" ? 8.f : 0.f;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x)
            ASSERT_NEAR(px[std::size_t(y) * kSize + x], pattern(x, y), tolerance) << x << "," << y;

    cutCopy(whole, half, 1, 2);
    const std::string e = readAll(half, px);
    EXPECT_NE(e.find(half.string()), std::string::npos)
        << "no error naming the file: '" << e << "'";
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(Formats, TruncatedImage, ::testing::Values(".tif", ".jpg", ".png"),
                         [](const auto& info) { return std::string(info.param + 1); });

TEST(TruncatedImageStack, OneSliceCutToAThirdIsAnErrorNamingIt) {
    test::ScratchDir dir("truncated-stack");
    for (int k = 0; k < 4; ++k)
        writeGray8(dir / ("s" + std::to_string(k) + ".tif"));
    const fs::path cut = dir / "s2.tif";
    cutCopy(dir / "s1.tif", cut, 1, 3);
    std::string e;
    try {
        io::StackReader stack(io::listStackFiles({dir.path().string()}), io::ChannelChoice::Auto);
        std::vector<float> buf(std::size_t(kSize) * kSize * 4);
        stack.readSlices(0, 4, buf.data());
    } catch (const Error& err) {
        e = err.what();
    }
    EXPECT_NE(e.find(cut.string()), std::string::npos)
        << "no error naming the slice: '" << e << "'";
}
