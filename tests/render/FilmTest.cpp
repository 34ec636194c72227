/// @file FilmTest.cpp
/// @brief The Film's planes: misses by default, set/get of every plane, hit counting, layout
/// (rows from the top, x fastest), and the sRGB curve against its formula.

#include <scanvdb/render/Film.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

using namespace scanvdb::render;

namespace {

/// A hit with a distinct value in every plane.
PixelSample aHit() {
    PixelSample s;
    s.hit = true;
    s.rgba = {0.1f, 0.2f, 0.3f, 1.f};
    s.z = 7.5f;
    s.p = {1.f, 2.f, 3.f};
    s.n = {0.f, 0.f, 1.f};
    s.value = 0.42f;
    return s;
}

} // namespace

TEST(Film, StartsAsMissesAndKeepsEveryPlane) {
    Film film(5, 3);
    EXPECT_EQ(film.pixelCount(), 15u);
    EXPECT_EQ(film.hitCount(), 0u);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            const PixelSample s = film.get(x, y);
            EXPECT_FALSE(s.hit);
            EXPECT_TRUE(std::isinf(s.z));
            EXPECT_EQ(s.rgba[3], 0.f);
        }
    const PixelSample s = aHit();
    film.set(4, 1, s);
    const PixelSample back = film.get(4, 1);
    EXPECT_TRUE(back.hit);
    EXPECT_EQ(back.rgba, s.rgba);
    EXPECT_EQ(back.z, 7.5f);
    EXPECT_EQ(back.p, s.p);
    EXPECT_EQ(back.n, s.n);
    EXPECT_EQ(back.value, 0.42f);
    EXPECT_EQ(film.hitCount(), 1u);
    // Row-major from the top, x fastest: pixel (4, 1) is element 1 * 5 + 4.
    EXPECT_EQ(film.rgba() + 4 * (1 * 5 + 4), film.rgba(4, 1));
    EXPECT_EQ(film.z()[1 * 5 + 4], 7.5f);
    EXPECT_EQ(film.p()[3 * (1 * 5 + 4) + 2], 3.f);
    EXPECT_EQ(film.value(4, 1), 0.42f);
    EXPECT_FALSE(film.get(3, 1).hit); // the neighbour is untouched
    film.setPixelAspect(2.5);
    EXPECT_EQ(film.pixelAspect(), 2.5);
}

TEST(Film, WithoutAovsKeepsColourValueAndHitAndReadsTheRestAsAMiss) {
    Film film(4, 2, false);
    EXPECT_FALSE(film.hasAovs());
    EXPECT_EQ(film.z(), nullptr);
    EXPECT_EQ(film.p(), nullptr);
    EXPECT_EQ(film.n(), nullptr);
    const PixelSample s = aHit();
    film.set(3, 1, s);
    const PixelSample back = film.get(3, 1);
    EXPECT_TRUE(back.hit);
    EXPECT_EQ(back.rgba, s.rgba);
    EXPECT_EQ(back.value, 0.42f);
    EXPECT_TRUE(std::isinf(back.z));
    EXPECT_EQ(back.p, (std::array<float, 3>{0.f, 0.f, 0.f}));
    EXPECT_EQ(back.n, (std::array<float, 3>{0.f, 0.f, 0.f}));
    EXPECT_EQ(film.hitCount(), 1u);
    EXPECT_TRUE(Film(4, 2).hasAovs());
}

TEST(Film, SrgbCurveMatchesItsDefinitionAndInverts) {
    for (float v : {0.f, 0.001f, 0.0031308f, 0.01f, 0.2f, 0.5f, 1.f}) {
        const double expect =
            v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(double(v), 1.0 / 2.4) - 0.055;
        EXPECT_NEAR(linearToSrgb(v), expect, 1e-6) << v;
        EXPECT_NEAR(srgbToLinear(linearToSrgb(v)), v, 1e-6) << v;
    }
    EXPECT_EQ(linearToSrgb(-1.f), 0.f); // clamped
    EXPECT_EQ(linearToSrgb(2.f), 1.f);
}
