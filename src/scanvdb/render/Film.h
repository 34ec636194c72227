#pragma once

/// @file Film.h
/// @brief The picture a render produces: float RGBA plus arbitrary-output-variable planes.
///
/// Pixels are stored row by row from the top row down (the raster convention of Camera.h),
/// x fastest. Beside the display colour each pixel keeps what a compositor or a test needs to
/// check the render against the scene: depth Z (the ray parameter of the hit, world units),
/// the world hit point P, the world outward normal N, a hit flag, and the mode's raw scalar
/// (the slice voxel value, the x-ray integral, the MIP maximum, the value at an iso hit). Z, P
/// and N are kept only when the film is made with them (see the constructor).
/// No OpenVDB here: a writer or a GPU path can fill or read it without the VDB headers.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace scanvdb::render {

/// The sRGB transfer curve: linear light to display code value, both clamped to [0, 1]. The
/// 8-bit writers apply it; the data modes (slice, x-ray, MIP) store srgbToLinear(grey) so that
/// an 8-bit file shows the grey ramp linearly in the data.
float linearToSrgb(float linear);
/// The inverse of linearToSrgb().
float srgbToLinear(float encoded);

/// What one pixel's shading produced. A miss has hit = false, the background colour and
/// Z = +inf, P = N = 0.
struct PixelSample {
    std::array<float, 4> rgba{0.f, 0.f, 0.f, 0.f};
    float z = 0.f;
    std::array<float, 3> p{0.f, 0.f, 0.f};
    std::array<float, 3> n{0.f, 0.f, 0.f};
    float value = 0.f;
    bool hit = false;
};

/// @warning Not synchronised: distinct pixels may be written from distinct threads, but one
/// pixel from one thread at a time.
class Film {
public:
    /// An empty 0 x 0 film.
    Film() = default;
    /// Every pixel starts as a miss: transparent black, Z = +inf.
    /// @param aovs keep the Z, P and N planes (28 of the 49 bytes of a pixel). A film without
    ///        them stores colour, value and hit only: set() drops the rest, get() returns them
    ///        as a miss has them, and z(), p() and n() are nullptr. A picture written as colour
    ///        alone needs no more, and at large sizes the planes' memory and first touch are a
    ///        visible part of a render.
    Film(int width, int height, bool aovs = true);

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    std::size_t pixelCount() const { return std::size_t(mWidth) * std::size_t(mHeight); }

    void set(int x, int y, const PixelSample& s);
    PixelSample get(int x, int y) const;

    /// Interleaved RGBA, 4 floats per pixel.
    float* rgba() { return mRgba.data(); }
    const float* rgba() const { return mRgba.data(); }
    float* rgba(int x, int y) { return mRgba.data() + 4 * index(x, y); }
    const float* rgba(int x, int y) const { return mRgba.data() + 4 * index(x, y); }
    /// Whether the Z, P and N planes are kept (see the constructor).
    bool hasAovs() const { return mAovs; }
    /// One float per pixel (nullptr without AOVs).
    const float* z() const { return mAovs ? mZ.data() : nullptr; }
    const float* value() const { return mValue.data(); }
    float value(int x, int y) const { return mValue[index(x, y)]; }
    /// Interleaved xyz, 3 floats per pixel (nullptr without AOVs).
    const float* p() const { return mAovs ? mP.data() : nullptr; }
    const float* n() const { return mAovs ? mN.data() : nullptr; }
    bool hit(int x, int y) const { return mHit[index(x, y)] != 0; }
    std::size_t hitCount() const;

    /// Width over height of one pixel as it should be displayed (1 = square pixels); a slice
    /// through anisotropic voxels keeps one pixel per voxel and records the voxel shape here.
    double pixelAspect() const { return mPixelAspect; }
    void setPixelAspect(double a) { mPixelAspect = a; }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(mWidth) + x; }

    int mWidth = 0, mHeight = 0;
    double mPixelAspect = 1.0;
    bool mAovs = true;
    /// Allocates without value-initialising, so that the constructor can fill the planes in
    /// parallel: the first touch of a large film's pages is what its set-up costs.
    template <typename T> struct UninitAllocator : std::allocator<T> {
        UninitAllocator() = default;
        template <typename U> UninitAllocator(const UninitAllocator<U>&) noexcept {}
        template <typename U> struct rebind { using other = UninitAllocator<U>; };
        template <typename U> void construct(U* p) { ::new (static_cast<void*>(p)) U; }
        template <typename U, typename... Args> void construct(U* p, Args&&... args) {
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
        }
    };
    template <typename T> using Plane = std::vector<T, UninitAllocator<T>>;

    Plane<float> mRgba, mZ, mP, mN, mValue;
    Plane<std::uint8_t> mHit;
};

} // namespace scanvdb::render
