/// @file ConvertBench.cpp
/// @brief `scanvdb_bench convert`: scanvdb's streamed conversion against the dense baseline.
///
/// Inputs: the 256x256x100 mosaic (256x256x100, 16-bit phantom, as PNG and as uncompressed
/// TIFF, to separate decoding from conversion) and a generated 1024^3 8-bit slice stack of
/// uncompressed TIFFs. Methods, each in its own child process:
///  - decode only: every slice read through the same reader (the floor of any converter);
///  - baseline: the whole dense volume loaded, then tools::copyFromDense (tolerance 0);
///  - scanvdb: openSource + buildGrid as `scanvdb convert` runs it (default band and halo),
///    and with --threshold none (every voxel kept).

#include "BenchCommands.h"
#include "BenchSupport.h"

#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/volume/GridBuilder.h>

#include <openvdb/tools/Dense.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace scanvdb::bench {

namespace {

struct Case {
    std::string name;
    io::SourceOptions source;
};

WorkResult decodeOnly(const io::SourceOptions& so) {
    auto src = io::openSource(so);
    const auto& info = src->info();
    std::vector<float> slab(info.sliceVoxels() * 8);
    double sum = 0;
    for (int k = 0; k < info.nz; k += 8) {
        const int n = std::min(8, info.nz - k);
        src->readSlices(k, n, slab.data());
        sum += slab[0];
    }
    return {sum, 0.0};
}

WorkResult baseline(const io::SourceOptions& so) {
    auto src = io::openSource(so);
    const auto& info = src->info();
    std::vector<float> dense(info.sliceVoxels() * std::size_t(info.nz));
    src->readSlices(0, info.nz, dense.data());
    const float scale = float(volume::defaultMapping(info.type).scale);
    for (float& v : dense)
        v *= scale;
    const openvdb::CoordBBox box(openvdb::Coord(0),
                                 openvdb::Coord(info.nx - 1, info.ny - 1, info.nz - 1));
    // The array is x fastest, then y, then z: OpenVDB's LayoutXYZ (z-major) wants z fastest
    // in memory for (x,y,z) order... LayoutXYZ means x varies slowest; use LayoutZYX.
    openvdb::tools::Dense<float, openvdb::tools::LayoutZYX> view(box, dense.data());
    auto grid = openvdb::FloatGrid::create(0.f);
    openvdb::tools::copyFromDense(view, *grid, 0.f);
    return {double(grid->activeVoxelCount()), double(grid->memUsage())};
}

WorkResult scanvdbConvert(const io::SourceOptions& so, bool keepAll) {
    auto src = io::openSource(so);
    volume::BuildOptions opt;
    opt.mapping = volume::defaultMapping(src->info().type);
    if (!keepAll)
        opt.lower = volume::automaticLowerBound(src->info().type, true);
    auto grid = volume::buildGrid(*src, opt);
    return {double(grid->activeVoxelCount()), double(grid->memUsage())};
}

/// A 1024^3-style phantom slice: a thick spherical shell (bone) around a solid interior
/// (tissue) in air, 8-bit, with a little noise in the air as scanners have.
void writeStackSlice(const fs::path& path, int n, int k) {
    std::vector<uint8_t> px(std::size_t(n) * n);
    const double c = 0.5 * (n - 1), r0 = 0.40 * n, r1 = 0.44 * n;
    uint32_t seed = 2654435761u * uint32_t(k + 1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            seed = seed * 1664525u + 1013904223u;
            const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
            uint8_t v = uint8_t((seed >> 24) % 5); // air noise 0..4 of 255
            if (r < r1)
                v = r < r0 ? 90 : 220;
            px[std::size_t(j) * n + i] = v;
        }
    auto out = OIIO::ImageOutput::create(path.string());
    OIIO::ImageSpec spec(n, n, 1, OIIO::TypeDesc::UINT8);
    spec.attribute("compression", "none");
    if (!out || !out->open(path.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, px.data()))
        throw std::runtime_error("cannot write " + path.string());
    out->close();
}

void printRow(const std::string& input, const std::string& method, const Measurement& m,
              double voxels, double baselineSeconds) {
    std::printf("| %s | %s | %s | %.0f | %s | %s | %.2fx | %.0f |\n", input.c_str(), method.c_str(),
                formatSeconds(m.medianSeconds).c_str(), voxels / m.medianSeconds / 1e6,
                formatMiB(double(m.peakRssKiB)).c_str(),
                m.result.outputBytes > 0 ? formatMiB(m.result.outputBytes / 1024.0).c_str() : "-",
                baselineSeconds / m.medianSeconds, m.result.checksum);
    std::fflush(stdout);
}

/// The memory target of a streamed conversion: the output grid, two slabs (8 slices of floats
/// each) and a fixed 100 MiB for the process (its libraries, the thread pool, the decoders);
/// @a open is the child that only opened the source (the process without the pipeline).
std::string targetLine(const std::string& input, const Measurement& m, double sliceVoxels,
                       const Measurement& open) {
    const double gridKiB = m.result.outputBytes / 1024.0;
    const double slabsKiB = 2.0 * 8.0 * sliceVoxels * sizeof(float) / 1024.0;
    const double targetKiB = gridKiB + slabsKiB + 100.0 * 1024.0;
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "- %s: scanvdb convert peaks at %s against the target %s (grid %s + two slabs "
                  "%s + fixed 100 MiB): %s; a child that only opens the source peaks at %s",
                  input.c_str(), formatMiB(double(m.peakRssKiB)).c_str(),
                  formatMiB(targetKiB).c_str(), formatMiB(gridKiB).c_str(),
                  formatMiB(slabsKiB).c_str(), double(m.peakRssKiB) <= targetKiB ? "met" : "missed",
                  formatMiB(double(open.peakRssKiB)).c_str());
    return buf;
}

} // namespace

int runConvertBench(const ConvertBenchOptions& opt) {
    fs::create_directories(opt.workDir);
    std::vector<Case> cases;
    {
        Case png{"report mosaic 256x256x100 u16 PNG", {}};
        png.source.inputs = {opt.mosaic};
        png.source.mosaic.tileWidth = png.source.mosaic.tileHeight = 256;
        png.source.mosaic.slices = 100;
        cases.push_back(png);

        // The same mosaic as an uncompressed TIFF: conversion without PNG's inflate.
        const fs::path tif = fs::path(opt.workDir) / "phantom-mosaic.tif";
        if (!fs::exists(tif)) {
            measureInChild(
                [&] {
                    auto in = OIIO::ImageInput::open(opt.mosaic);
                    if (!in)
                        throw std::runtime_error("cannot open " + opt.mosaic);
                    OIIO::ImageSpec spec = in->spec();
                    std::vector<uint16_t> px(std::size_t(spec.width) * spec.height *
                                             spec.nchannels);
                    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT16, px.data());
                    auto out = OIIO::ImageOutput::create(tif.string());
                    spec.attribute("compression", "none");
                    out->open(tif.string(), spec);
                    out->write_image(OIIO::TypeDesc::UINT16, px.data());
                    out->close();
                    return WorkResult{};
                },
                1);
        }
        Case t = png;
        t.name = "report mosaic 256x256x100 u16 TIFF";
        t.source.inputs = {tif.string()};
        cases.push_back(t);
    }
    if (opt.stackSize > 0) {
        const int n = opt.stackSize;
        const fs::path dir = fs::path(opt.workDir) / ("stack" + std::to_string(n));
        if (!fs::exists(dir / ("s" + std::to_string(n - 1) + ".tif"))) {
            fs::create_directories(dir);
            measureInChild(
                [&] {
                    for (int k = 0; k < n; ++k)
                        writeStackSlice(dir / ("s" + std::to_string(k) + ".tif"), n, k);
                    return WorkResult{};
                },
                1);
        }
        Case s{"stack " + std::to_string(n) + "^3 u8 TIFF", {}};
        s.source.inputs = {dir.string()};
        cases.push_back(s);
    }

    std::vector<std::string> targets;
    std::printf("| input | method | median time | Mvoxels/s | peak RSS | grid memory | vs baseline "
                "| active voxels |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const Case& c : cases) {
        const int repeats = c.name.rfind("stack", 0) == 0 ? opt.stackRepeats : opt.repeats;
        // Volume size, read in a child so the parent starts no threads.
        const Measurement dims = measureInChild(
            [&] {
                auto src = io::openSource(c.source);
                return WorkResult{double(src->info().sliceVoxels()) * src->info().nz,
                                  double(src->info().nz)};
            },
            1);
        const double voxels = dims.result.checksum;
        const Measurement base = measureInChild([&] { return baseline(c.source); }, repeats);
        const Measurement decode = measureInChild([&] { return decodeOnly(c.source); }, repeats);
        const Measurement ours =
            measureInChild([&] { return scanvdbConvert(c.source, false); }, repeats);
        const Measurement all =
            measureInChild([&] { return scanvdbConvert(c.source, true); }, repeats);
        printRow(c.name, "decode only (floor)", decode, voxels, base.medianSeconds);
        printRow(c.name, "baseline: dense load + copyFromDense", base, voxels, base.medianSeconds);
        printRow(c.name, "scanvdb convert (band + halo 2)", ours, voxels, base.medianSeconds);
        printRow(c.name, "scanvdb convert --threshold none", all, voxels, base.medianSeconds);
        targets.push_back(targetLine(c.name, ours, voxels / dims.result.outputBytes, dims));
    }
    std::printf("\n");
    for (const std::string& line : targets)
        std::printf("%s\n", line.c_str());
    return 0;
}

} // namespace scanvdb::bench
