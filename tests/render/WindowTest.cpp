/// @file WindowTest.cpp
/// @brief Display windows: level/width arithmetic, the presets, and slice, MIP and x-ray grey
/// against the window applied by hand to the voxels.

#include <scanvdb/core/Error.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/render/Window.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;

namespace {

class WindowTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// Random "Hounsfield" values in [-1000, 1000) at every voxel of [0, dims-1].
openvdb::FloatGrid::Ptr randomGrid(const Coord& dims, const openvdb::Vec3d& voxel) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1000.f, 1000.f);
    return scanvdb::analysis::sampleField([&](const openvdb::Vec3d&) { return u(rng); }, dims,
                                          scanvdb::analysis::scaleTranslate(voxel));
}

float byHand(float v, float lo, float hi) {
    return std::clamp((v - lo) / (hi - lo), 0.f, 1.f);
}

} // namespace

TEST_F(WindowTest, LevelWidthAndPresets) {
    const auto w = windowFromLevelWidth(40.0, 400.0);
    EXPECT_FLOAT_EQ(w[0], -160.f);
    EXPECT_FLOAT_EQ(w[1], 240.f);
    EXPECT_EQ(windowPreset("soft"), w);
    EXPECT_EQ(windowPreset("lung"), windowFromLevelWidth(-600.0, 1500.0));
    EXPECT_EQ(windowPreset("brain"), windowFromLevelWidth(40.0, 80.0));
    EXPECT_EQ(windowPreset("bone"), windowFromLevelWidth(400.0, 1800.0));
    EXPECT_THROW(windowPreset("liver"), scanvdb::ParameterError);
    EXPECT_THROW(windowFromLevelWidth(0.0, 0.0), scanvdb::ParameterError);
    EXPECT_THROW(windowFromLevelWidth(0.0, -5.0), scanvdb::ParameterError);
    EXPECT_FLOAT_EQ(windowGrey(w, -500.f), 0.f);
    EXPECT_FLOAT_EQ(windowGrey(w, 40.f), 0.5f);
    EXPECT_FLOAT_EQ(windowGrey(w, 900.f), 1.f);
}

TEST_F(WindowTest, ParsedFromPresetOrLevelWidth) {
    EXPECT_EQ(parseWindow("bone"), windowFromLevelWidth(400.0, 1800.0));
    const auto w = parseWindow("-600,1500");
    EXPECT_FLOAT_EQ(w[0], -1350.f);
    EXPECT_FLOAT_EQ(w[1], 150.f);
    for (const char* bad : {"", "bones", "40", "40,", ",400", "40,400,1", "40,-4", "a,b", "40, 400",
                            "nan,400", "40,inf"})
        EXPECT_THROW(parseWindow(bad), scanvdb::ParameterError) << bad;
}

TEST_F(WindowTest, SliceAndMipGreyIsTheWindowedValue) {
    const Coord dims(6, 5, 4);
    auto grid = randomGrid(dims, {1.0, 1.0, 1.0});
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = 6;
    cs.height = 4;
    cs.frame = 6.0;
    const Camera camera(cs, scene.worldBounds());
    auto acc = grid->getConstAccessor();
    RenderSettings s;
    s.window = windowFromLevelWidth(100.0, 600.0);
    const float lo = (*s.window)[0], hi = (*s.window)[1];

    s.mode = Mode::Slice;
    s.slice.axis = 2;
    s.slice.index = 2;
    const Film slice = renderImage(scene, camera, s);
    int clipped = 0;
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 6; ++x) {
            const float v = acc.getValue(Coord(x, 4 - y, 2));
            EXPECT_EQ(slice.value(x, y), v); // the value stays the data's
            EXPECT_NEAR(linearToSrgb(slice.rgba(x, y)[0]), byHand(v, lo, hi), 1e-5);
            clipped += v < lo || v > hi;
        }
    EXPECT_GT(clipped, 0); // the window clips some voxels: not the value range in disguise

    s.mode = Mode::Mip;
    s.iso.step = 1.0;
    const Film mip = renderImage(scene, camera, s);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            float mx = -1e30f;
            for (int j = 0; j < 5; ++j)
                mx = std::max(mx, acc.getValue(Coord(x, j, 3 - y)));
            EXPECT_NEAR(linearToSrgb(mip.rgba(x, y)[0]), byHand(mx, lo, hi), 1e-5);
        }
}

TEST_F(WindowTest, XRaySumsTheWindowedGrey) {
    const Coord dims(6, 5, 4);
    auto grid = randomGrid(dims, {1.0, 1.0, 1.0});
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = 6;
    cs.height = 4;
    cs.frame = 6.0;
    const Camera camera(cs, scene.worldBounds());
    auto acc = grid->getConstAccessor();
    RenderSettings s;
    s.mode = Mode::XRay;
    s.iso.step = 1.0;
    s.window = windowPreset("soft");
    const Film xray = renderImage(scene, camera, s);
    std::vector<double> sums;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            double sum = 0.0;
            for (int j = 0; j < 5; ++j)
                sum += windowGrey(*s.window, acc.getValue(Coord(x, j, 3 - y)));
            EXPECT_NEAR(xray.value(x, y), sum, 1e-5 * std::max(1.0, sum));
            sums.push_back(sum);
        }
    const double peak = *std::max_element(sums.begin(), sums.end());
    ASSERT_GT(peak, 0.0);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x)
            EXPECT_NEAR(linearToSrgb(xray.rgba(x, y)[0]), sums[std::size_t(y * 6 + x)] / peak,
                        1e-4);
}
