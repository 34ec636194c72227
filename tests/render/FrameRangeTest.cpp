/// @file FrameRangeTest.cpp
/// @brief Parts of an animation (frames first..last) are the frames of the whole animation,
/// bit for bit, against renderAnimation() rendering all of them.

#include <scanvdb/core/Error.h>
#include <scanvdb/render/FrameRange.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cstring>
#include <map>

using namespace scanvdb::render;

namespace {

class FrameRangeTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

bool sameFilm(const Film& a, const Film& b) {
    return a.width() == b.width() && a.height() == b.height() &&
           std::memcmp(a.rgba(), b.rgba(), a.pixelCount() * 4 * sizeof(float)) == 0 &&
           std::memcmp(a.z(), b.z(), a.pixelCount() * sizeof(float)) == 0 &&
           std::memcmp(a.n(), b.n(), a.pixelCount() * 3 * sizeof(float)) == 0;
}

std::map<int, Film> frames(const VolumeScene& scene, const RenderSettings& s, const Sweep& sweep,
                           const FrameRange* range) {
    std::map<int, Film> out;
    CameraSettings cam;
    cam.width = cam.height = 40;
    cam.elevationDeg = 20.0;
    const FrameSink sink = [&out](int f, const Film& film) { out.emplace(f, film); };
    if (range)
        renderFrames(scene, cam, s, sweep, *range, sink);
    else
        renderAnimation(scene, cam, s, sweep, sink);
    return out;
}

} // namespace

TEST_F(FrameRangeTest, PartsAreTheFramesOfTheWhole) {
    auto grid = scanvdb::analysis::makeGaussianBlob(5.0, {12, 11, 10}, {24, 22, 20});
    const VolumeScene scene(grid);
    for (const Sweep::Parameter p : {Sweep::Parameter::Azimuth, Sweep::Parameter::Iso}) {
        RenderSettings s;
        s.mode = p == Sweep::Parameter::Iso ? Mode::Phong : Mode::Mip;
        Sweep sweep;
        sweep.parameter = p;
        sweep.from = p == Sweep::Parameter::Iso ? 0.3 : 0.0;
        sweep.to = p == Sweep::Parameter::Iso ? 0.7 : 300.0;
        sweep.frames = 7;
        const std::map<int, Film> whole = frames(scene, s, sweep, nullptr);
        ASSERT_EQ(whole.size(), 7u);
        // Neighbouring frames differ: the test would see a frame taken for another.
        EXPECT_FALSE(sameFilm(whole.at(2), whole.at(3)));
        for (const FrameRange r : {FrameRange{0, 2}, FrameRange{3, 6}, FrameRange{5, 5}}) {
            const std::map<int, Film> part = frames(scene, s, sweep, &r);
            ASSERT_EQ(int(part.size()), r.count());
            for (const auto& [f, film] : part) {
                ASSERT_GE(f, r.first);
                ASSERT_LE(f, r.last);
                EXPECT_TRUE(sameFilm(film, whole.at(f))) << "frame " << f;
            }
        }
    }
}

TEST_F(FrameRangeTest, RangesOutsideTheAnimationAreRefused) {
    Sweep sweep;
    sweep.frames = 4;
    EXPECT_NO_THROW(checkFrameRange({0, 3}, sweep));
    EXPECT_NO_THROW(checkFrameRange({2, 2}, sweep));
    EXPECT_THROW(checkFrameRange({0, 4}, sweep), scanvdb::ParameterError);
    EXPECT_THROW(checkFrameRange({3, 2}, sweep), scanvdb::ParameterError);
    EXPECT_THROW(checkFrameRange({-1, 2}, sweep), scanvdb::ParameterError);
    EXPECT_EQ(allFrames(sweep).count(), 4);
}
