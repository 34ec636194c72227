#include <scanvdb/render/Film.h>

#include <scanvdb/core/Memory.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace scanvdb::render {

float linearToSrgb(float x) {
    if (!(x > 0.f))
        return 0.f;
    if (x >= 1.f)
        return 1.f;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.f / 2.4f) - 0.055f;
}

float srgbToLinear(float x) {
    if (!(x > 0.f))
        return 0.f;
    if (x >= 1.f)
        return 1.f;
    return x <= 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
}

Film::Film(int width, int height, bool aovs)
    : mWidth(std::max(width, 0)), mHeight(std::max(height, 0)), mAovs(aovs) {
    const std::size_t n = pixelCount();
    // Colour and value floats plus the hit flag per pixel; with AOVs depth, point and normal;
    // and the 8-bit copy (up to 4 bytes a pixel) that a picture is encoded from afterwards,
    // which would otherwise be the allocation that fails, after the whole trace.
    core::requireMemory(double(n) * ((aovs ? 12 : 5) * sizeof(float) + 1 + 4),
                        "an image of " + std::to_string(mWidth) + "x" + std::to_string(mHeight), "",
                        "width");
    mRgba.resize(4 * n);
    mValue.resize(n);
    mHit.resize(n);
    if (aovs) {
        mZ.resize(n);
        mP.resize(3 * n);
        mN.resize(3 * n);
    }
    // Rows of pixels in parallel: each thread's first touch faults in its own pages.
    const float inf = std::numeric_limits<float>::infinity();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16384),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          const std::size_t a = r.begin(), m = r.size();
                          std::fill_n(mRgba.begin() + 4 * a, 4 * m, 0.f);
                          std::fill_n(mValue.begin() + a, m, 0.f);
                          std::fill_n(mHit.begin() + a, m, std::uint8_t(0));
                          if (mAovs) {
                              std::fill_n(mZ.begin() + a, m, inf);
                              std::fill_n(mP.begin() + 3 * a, 3 * m, 0.f);
                              std::fill_n(mN.begin() + 3 * a, 3 * m, 0.f);
                          }
                      });
}

void Film::set(int x, int y, const PixelSample& s) {
    const std::size_t i = index(x, y);
    std::copy(s.rgba.begin(), s.rgba.end(), mRgba.begin() + 4 * i);
    if (mAovs) {
        std::copy(s.p.begin(), s.p.end(), mP.begin() + 3 * i);
        std::copy(s.n.begin(), s.n.end(), mN.begin() + 3 * i);
        mZ[i] = s.hit ? s.z : std::numeric_limits<float>::infinity();
    }
    mValue[i] = s.value;
    mHit[i] = s.hit ? 1 : 0;
}

PixelSample Film::get(int x, int y) const {
    const std::size_t i = index(x, y);
    PixelSample s;
    std::copy_n(mRgba.begin() + 4 * i, 4, s.rgba.begin());
    if (mAovs) {
        std::copy_n(mP.begin() + 3 * i, 3, s.p.begin());
        std::copy_n(mN.begin() + 3 * i, 3, s.n.begin());
        s.z = mZ[i];
    } else {
        s.z = std::numeric_limits<float>::infinity();
    }
    s.value = mValue[i];
    s.hit = mHit[i] != 0;
    return s;
}

std::size_t Film::hitCount() const {
    return std::size_t(std::count(mHit.begin(), mHit.end(), std::uint8_t(1)));
}

} // namespace scanvdb::render
