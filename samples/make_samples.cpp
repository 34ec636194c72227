/// @file make_samples.cpp
/// @brief Makes the shipped samples: the MRI head as a report-style mosaic, and a synthetic
/// CT-like phantom mosaic of 100 slices of 256x256 (docs/ORIGINS.md) whose geometry is known
/// exactly.
///
///   make_samples mri-mosaic brainsmall.den OUT.png   (10x9 tiles of 128x128, 84 slices)
///   make_samples phantom OUT.png                     (10x10 tiles of 256x256, 16-bit)
///
/// Both write mosaics in the layout `scanvdb convert` reads: slice k at tile (k % cols,
/// k / cols) from the top-left, image row 0 = the slice's top (largest j).

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/io/RawReader.h>
#include <scanvdb/output/ImageProxy.h>

#include <CLI/CLI.hpp>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

namespace {

template <typename T>
void writeMosaic(const std::string& path, const std::vector<T>& volume, int nx, int ny, int nz,
                 int cols, OIIO::TypeDesc type) {
    const int rows = (nz + cols - 1) / cols;
    const int w = cols * nx, h = rows * ny;
    std::vector<T> image(std::size_t(w) * h, T(0));
    for (int k = 0; k < nz; ++k) {
        const int tx = (k % cols) * nx, ty = (k / cols) * ny;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                image[std::size_t(ty + ny - 1 - j) * w + tx + i] =
                    volume[(std::size_t(k) * ny + j) * nx + i];
    }
    scanvdb::core::OutputSet outputs(/*overwrite=*/true);
    scanvdb::core::PendingOutput& out = outputs.add(path);
    scanvdb::output::CheckedProxy proxy(out.open(), path);
    auto img = OIIO::ImageOutput::create(path);
    if (!img || !img->set_ioproxy(&proxy))
        throw scanvdb::Error(path, "cannot create image: " + OIIO::geterror());
    OIIO::ImageSpec spec(w, h, 1, type);
    if (!img->open(path, spec) || !img->write_image(type, image.data()) || !img->close())
        throw scanvdb::Error(path, "cannot write image: " + img->geterror());
    img.reset();
    out.finish();
    outputs.commit();
    std::cout << path << ": " << cols << "x" << rows << " tiles of " << nx << "x" << ny << ", "
              << nz << " slices\n";
}

void mriMosaic(const std::string& den, const std::string& out) {
    const scanvdb::io::RawLayout layout = scanvdb::io::readDenHeader(den);
    scanvdb::io::RawReader reader(den, layout, "den");
    const auto& info = reader.info();
    std::vector<float> values(info.sliceVoxels() * info.nz);
    reader.readSlices(0, info.nz, values.data());
    std::vector<uint8_t> bytes(values.begin(), values.end());
    writeMosaic(out, bytes, info.nx, info.ny, info.nz, 10, OIIO::TypeDesc::UINT8);
}

/// Smoothed inside indicator of an ellipsoid: 1 deep inside, 0 outside, 0.5 on the surface,
/// ramping over about one voxel (partial volume, as a scanner sees it).
double ellipsoid(double x, double y, double z, double cx, double cy, double cz, double ax,
                 double ay, double az) {
    const double r = std::sqrt(std::pow((x - cx) / ax, 2) + std::pow((y - cy) / ay, 2) +
                               std::pow((z - cz) / az, 2));
    const double meanAxis = (ax + ay + az) / 3.0;
    const double d = (1.0 - r) * meanAxis; // ~ signed distance in voxels, > 0 inside
    return 0.5 + 0.5 * std::tanh(2.0 * d);
}

void phantom(const std::string& out) {
    // A CT-like head of 256x256x100 voxels: skin/soft tissue, a skull shell, brain, two eyes.
    // Values (of full scale): air 0, soft tissue 0.25, bone 0.8, brain 0.35, eyes 0.15.
    const int nx = 256, ny = 256, nz = 100;
    std::vector<uint16_t> volume(std::size_t(nx) * ny * nz);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const double x = i, y = j, z = k;
                const double skin = ellipsoid(x, y, z, 128, 128, 50, 100, 115, 46);
                const double skullOut = ellipsoid(x, y, z, 128, 128, 50, 92, 106, 42);
                const double skullIn = ellipsoid(x, y, z, 128, 128, 50, 84, 98, 37);
                const double eyes = ellipsoid(x, y, z, 95, 215, 45, 14, 12, 12) +
                                    ellipsoid(x, y, z, 161, 215, 45, 14, 12, 12);
                double v = 0.25 * skin + (0.8 - 0.25) * skullOut + (0.35 - 0.8) * skullIn;
                v += (0.15 - 0.25) * std::min(1.0, eyes);
                volume[(std::size_t(k) * ny + j) * nx + i] =
                    uint16_t(std::lround(std::clamp(v, 0.0, 1.0) * 65535.0));
            }
    writeMosaic(out, volume, nx, ny, nz, 10, OIIO::TypeDesc::UINT16);
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Makes scanvdb's sample mosaics"};
    app.require_subcommand(1);
    std::string den, out;
    auto* mri = app.add_subcommand("mri-mosaic", "The MRI head (.den) as a 10x9 mosaic PNG");
    mri->add_option("den", den, "brainsmall.den")->required();
    mri->add_option("output", out, "Output PNG")->required();
    auto* ph = app.add_subcommand("phantom", "A 256x256x100 16-bit CT-like phantom mosaic PNG");
    ph->add_option("output", out, "Output PNG")->required();
    try {
        app.parse(argc, argv);
        if (*mri)
            mriMosaic(den, out);
        if (*ph)
            phantom(out);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::cerr << "make_samples: " << e.what() << "\n";
        return EXIT_FAILURE;
    }
    return EXIT_SUCCESS;
}
