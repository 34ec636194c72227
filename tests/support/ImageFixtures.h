#pragma once

/// @file ImageFixtures.h
/// @brief Writes test inputs (mosaics, slice files, raw volumes) from a function of the index,
/// so that converted grids can be checked against the same function.

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace scanvdb::test {

/// A volume of 16-bit samples as a function of (i, j, k): j = 0 is the bottom row.
using Sample16 = std::function<uint16_t(int i, int j, int k)>;

/// Writes a 16-bit gray image of w x h pixels, pixel(x, y) with y = 0 the top row.
inline void writeGray16(const std::filesystem::path& path, int w, int h,
                        const std::function<uint16_t(int x, int y)>& pixel) {
    std::vector<uint16_t> data(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            data[std::size_t(y) * w + x] = pixel(x, y);
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out)
        throw std::runtime_error("cannot create " + path.string());
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::UINT16);
    if (!out->open(path.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT16, data.data()) ||
        !out->close())
        throw std::runtime_error("cannot write " + path.string());
}

/// A mosaic of nz slices of nx x ny in @a cols columns with @a gutter pixels between tiles
/// (gutter pixels hold 65535, so a reader that reads them is caught).
inline void writeMosaic16(const std::filesystem::path& path, int nx, int ny, int nz, int cols,
                          int gutter, const Sample16& f) {
    const int rows = (nz + cols - 1) / cols;
    const int w = cols * nx + (cols - 1) * gutter, h = rows * ny + (rows - 1) * gutter;
    writeGray16(path, w, h, [&](int x, int y) -> uint16_t {
        const int tx = x / (nx + gutter), ty = y / (ny + gutter);
        const int i = x % (nx + gutter), row = y % (ny + gutter);
        const int k = ty * cols + tx;
        if (i >= nx || row >= ny)
            return 65535;
        if (k >= nz)
            return 0;
        return f(i, ny - 1 - row, k);
    });
}

/// One 16-bit image per slice, named prefix0.png, prefix1.png, ... (natural order matters).
inline void writeStack16(const std::filesystem::path& dir, const std::string& prefix, int nx,
                         int ny, int nz, const Sample16& f) {
    std::filesystem::create_directories(dir);
    for (int k = 0; k < nz; ++k)
        writeGray16(dir / (prefix + std::to_string(k) + ".png"), nx, ny,
                    [&](int x, int y) { return f(x, ny - 1 - y, k); });
}

/// A little-endian raw file of float samples, x fastest.
inline void writeRawF32(const std::filesystem::path& path, int nx, int ny, int nz,
                        const std::function<float(int, int, int)>& f) {
    std::ofstream out(path, std::ios::binary);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const float v = f(i, j, k);
                out.write(reinterpret_cast<const char*>(&v), sizeof(v));
            }
}

} // namespace scanvdb::test
