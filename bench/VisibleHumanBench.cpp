/// @file VisibleHumanBench.cpp
/// @brief `scanvdb_bench convert --vh`: a colour slice stack of the Visible Human male's size
/// (1,871 RGB slices of 2048x1216, 4.66 G voxels), made procedurally, converted as
/// `scanvdb convert DIR --rgb --threshold T` converts it.
///
/// The stand-in: per slice, a body in blue gel: head (scalp, skull, brain), neck, torso (skin,
/// subcutaneous fat, muscle, ribs, spine, lungs, heart, liver, bowel), arms beside it, then
/// two legs (femur, tibia) down to the feet; 8-bit sRGB colours near those of cryosection
/// photographs, with a little noise everywhere and slow changes along z. Written once as PNG
/// (the Visible Human's own format) and reused.

#include "BenchCommands.h"
#include "BenchSupport.h"

#include <scanvdb/core/OutputSet.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/ColorGrid.h>
#include <scanvdb/volume/GridBuilder.h>
#include <scanvdb/volume/GridMetadata.h>

#include <OpenImageIO/imageio.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

namespace fs = std::filesystem;

namespace scanvdb::bench {

namespace {

struct Rgb {
    int r, g, b;
};

constexpr Rgb kGel{15, 30, 70}, kSkin{200, 150, 120}, kFat{230, 200, 140}, kMuscle{150, 50, 45},
    kBone{235, 225, 205}, kMarrow{190, 110, 70}, kBrain{190, 150, 140}, kLung{150, 90, 90},
    kHeart{130, 40, 40}, kLiver{120, 50, 40}, kBowel{170, 120, 90};

/// Where (x, y) lies in the ellipse of centre (cx, cy) and semi-axes (ax, ay): below 1 inside.
double rho(double x, double y, double cx, double cy, double ax, double ay) {
    const double u = (x - cx) / ax, v = (y - cy) / ay;
    return std::sqrt(u * u + v * v);
}

/// A limb or a head: skin, fat, then @a inner; a bone (with marrow) of radius @a bone at the
/// centre when bone > 0.
Rgb limb(double p, double x, double y, double cx, double cy, double a, double bone, Rgb inner) {
    if (p > 1.0 - 8.0 / a)
        return kSkin;
    if (p > 1.0 - 30.0 / a)
        return kFat;
    const double r = std::hypot(x - cx, y - cy);
    if (bone > 0 && r < bone)
        return r < 0.55 * bone ? kMarrow : kBone;
    return inner;
}

/// Loops of bowel: a checkerboard of soft blobs that drifts along z.
bool bowel(double x, double y, double t) {
    // sin(a) * sin(b) > 0.1, with the sines of a period's worth of cells looked up.
    constexpr int kSteps = 1024;
    static const std::vector<double> sines = [] {
        std::vector<double> s(kSteps);
        for (int i = 0; i < kSteps; ++i)
            s[std::size_t(i)] = std::sin(2 * M_PI * i / kSteps);
        return s;
    }();
    auto sine = [](double a) {
        const double u = a / (2 * M_PI);
        return sines[std::size_t(int((u - std::floor(u)) * kSteps) % kSteps)];
    };
    return sine(x / 23.0 + 9 * t) * sine(y / 19.0 - 7 * t) > 0.1;
}

/// The colour of pixel (x, y) (centred, y up) of slice t (0 = top of the head, 1 = the soles).
Rgb bodyColor(double x, double y, double t) {
    if (t < 0.13) { // head: scalp, skull, brain
        const double s = std::sin(M_PI * std::min(1.0, (t + 0.02) / 0.15));
        const double ax = 250 * s + 20, ay = 290 * s + 20;
        const double p = rho(x, y, 0, 0, ax, ay);
        if (p >= 1)
            return kGel;
        if (p > 1.0 - 8.0 / ax)
            return kSkin;
        if (p > 1.0 - 45.0 / ax)
            return p > 1.0 - 20.0 / ax ? kFat : kBone;
        return kBrain;
    }
    if (t < 0.17) { // neck
        const double p = rho(x, y, 0, 20, 170, 180);
        return p >= 1 ? kGel : limb(p, x, y, 0, 20, 170, 0, kMuscle);
    }
    if (t < 0.52) { // torso with the arms beside it
        const double w = t < 0.22 ? 0.85 + 3.0 * (t - 0.17) : 1.0;
        const double ax = 480 * w, ay = 330;
        for (double side : {-1.0, 1.0}) {
            const double cx = side * (ax + 140), r = 95;
            const double p = rho(x, y, cx, 0, r, r);
            if (p < 1)
                return limb(p, x, y, cx, 0, r, 28, kMuscle);
        }
        const double p = rho(x, y, 0, 0, ax, ay);
        if (p >= 1)
            return kGel;
        if (p > 1.0 - 8.0 / ay)
            return kSkin;
        if (p > 1.0 - 50.0 / ay)
            return kFat;
        if (std::hypot(x, y + 230) < 50) // spine, at the back (y down is posterior)
            return std::hypot(x, y + 230) < 25 ? kMarrow : kBone;
        if (t < 0.36 && p > 0.80 && p < 0.86 && std::cos(14 * std::atan2(y, x) + 40 * t) > 0.2)
            return kBone; // ribs
        if (p > 0.80)
            return kMuscle;
        if (t < 0.34) {
            if (rho(x, y, 60, 40, 110, 120) < 1)
                return kHeart;
            if (rho(x, y, -220, 0, 170, 220) < 1 || rho(x, y, 230, -20, 160, 210) < 1)
                return kLung;
            return kMuscle;
        }
        if (t < 0.42 && rho(x, y, -150, 20, 230, 200) < 1)
            return kLiver;
        if (bowel(x, y, t))
            return kBowel;
        return kMuscle;
    }
    // Legs, from the thighs to the ankles, then the feet.
    const double u = (t - 0.52) / 0.48;
    const double r = u < 0.95 ? 240 - 130 * u : 120;
    const double bone = 45 - 15 * u;
    for (double side : {-1.0, 1.0}) {
        const double cx = side * 250, cy = u < 0.95 ? 0 : 60;
        const double ay = u < 0.95 ? r : 250;
        const double p = rho(x, y, cx, cy, r, ay);
        if (p < 1)
            return limb(p, x, y, cx, cy, r, bone, kMuscle);
    }
    return kGel;
}

/// Slice @a k of @a nz as 8-bit RGB, row 0 at the top.
void writeVhSlice(const fs::path& path, int nx, int ny, int nz, int k) {
    std::vector<uint8_t> px(std::size_t(nx) * ny * 3);
    const double t = double(k) / std::max(1, nz - 1);
    // The layout is drawn at full size (2048x1216): a smaller stand-in scales it.
    const double scale = 2048.0 / nx;
    uint32_t seed = 2654435761u * uint32_t(k + 1);
    std::vector<int> drift(
        static_cast<std::size_t>(nx)); // a slow tint across the slice and along z
    for (int i = 0; i < nx; ++i)
        drift[std::size_t(i)] = int(6 * std::sin(0.02 * k + (i - 0.5 * nx) * scale / 300.0));
    for (int row = 0; row < ny; ++row)
        for (int i = 0; i < nx; ++i) {
            const double x = (i - 0.5 * nx) * scale, y = (0.5 * ny - row) * scale;
            const Rgb c = bodyColor(x, y, t);
            seed = seed * 1664525u + 1013904223u;
            const int noise = int((seed >> 24) % 13) - 6; // +-6 counts
            uint8_t* out = &px[(std::size_t(row) * nx + i) * 3];
            const int d = drift[std::size_t(i)];
            out[0] = uint8_t(std::clamp(c.r + noise + d, 0, 255));
            out[1] = uint8_t(std::clamp(c.g + noise, 0, 255));
            out[2] = uint8_t(std::clamp(c.b + noise - d, 0, 255));
        }
    auto out = OIIO::ImageOutput::create(path.string());
    OIIO::ImageSpec spec(nx, ny, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("png:compressionLevel", 1); // zlib's fastest: the files are written once
    const fs::path tmp = path.string() + ".part.png";
    if (!out || !out->open(tmp.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, px.data()) || !out->close())
        throw std::runtime_error("cannot write " + path.string());
    fs::rename(tmp, path);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string sliceName(int k) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "vh%04d.png", k);
    return buf;
}

/// The stand-in's slices, written once into @a dir (reused when the last one is there).
void makeSlices(const fs::path& dir, int nx, int ny, int nz) {
    if (fs::exists(dir / sliceName(nz - 1)))
        return;
    fs::create_directories(dir);
    const Measurement made = measureInChild(
        [&] {
            tbb::parallel_for(0, nz, [&](int k) {
                if (!fs::exists(dir / sliceName(k)))
                    writeVhSlice(dir / sliceName(k), nx, ny, nz, k);
            });
            return WorkResult{};
        },
        1);
    std::printf("wrote %d PNG slices of %dx%d in %s (%s)\n\n", nz, nx, ny,
                formatSeconds(made.medianSeconds).c_str(), dir.c_str());
}

/// The floor: every slice decoded once (luma, as the density grid reads it), in parallel.
Measurement decodeOnce(const io::SourceOptions& so) {
    return measureInChild(
        [&] {
            auto src = io::openSource(so);
            const std::size_t n = src->info().sliceVoxels();
            tbb::parallel_for(0, src->info().nz, [&](int k) {
                thread_local std::vector<float> slice;
                slice.resize(n);
                src->readSlices(k, 1, slice.data());
            });
            return WorkResult{};
        },
        1);
}

/// What the conversion child reports through a file (its memory is measured, not the
/// parent's).
struct Phases {
    double open = 0, build = 0, color = 0, write = 0;
    double active = 0, densityBytes = 0, colorBytes = 0;
};

/// `scanvdb convert DIR --rgb --threshold T -o OUT`, step by step, in this process.
Phases convertRgb(const io::SourceOptions& so, const ConvertBenchOptions& opt) {
    Phases ph;
    auto t0 = std::chrono::steady_clock::now();
    auto src = io::openSource(so);
    ph.open = secondsSince(t0);
    volume::BuildOptions build;
    build.mapping = volume::defaultMapping(src->info().type);
    build.lower = float(opt.vhThreshold);
    t0 = std::chrono::steady_clock::now();
    auto density = volume::buildGrid(*src, build);
    volume::stampBuildMetadata(*density, *src, build, volume::UpAxis::Z);
    ph.build = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    auto color = volume::buildScanColorGrid(*density, so, build.mapping);
    color->setSaveFloatAsHalf(true);
    volume::stampProvenance(*color, volume::UpAxis::Z);
    ph.color = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    fs::create_directories(fs::path(opt.vhOutput).parent_path());
    core::OutputSet outputs(true);
    core::PendingOutput& out = outputs.add(opt.vhOutput);
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("scanvdb_bench convert --vh"));
    store::writeVdb(out, {density, color}, meta, store::Compression::Blosc);
    outputs.commit();
    ph.write = secondsSince(t0);
    ph.active = double(density->activeVoxelCount());
    ph.densityBytes = double(density->memUsage());
    ph.colorBytes = double(color->memUsage());
    return ph;
}

} // namespace

int runVisibleHumanBench(const ConvertBenchOptions& opt) {
    const int nx = std::max(8, int(std::lround(2048 * opt.vhScale)));
    const int ny = std::max(8, int(std::lround(1216 * opt.vhScale)));
    const int nz = std::max(8, int(std::lround(1871 * opt.vhScale)));
    const fs::path dir = fs::path(opt.workDir) / ("vh" + std::to_string(nx) + "x" +
                                                  std::to_string(ny) + "x" + std::to_string(nz));
    const double voxels = double(nx) * ny * nz;
    const int cores = tbb::this_task_arena::max_concurrency();
    makeSlices(dir, nx, ny, nz);
    io::SourceOptions so;
    so.inputs = {dir.string()};
    const Measurement decode = decodeOnce(so);
    const fs::path phasesFile = fs::path(opt.workDir) / "vh-phases.txt";
    const Measurement conv = measureInChild(
        [&] {
            const Phases p = convertRgb(so, opt);
            std::ofstream f(phasesFile);
            f.precision(17);
            f << p.open << ' ' << p.build << ' ' << p.color << ' ' << p.write << ' ' << p.active
              << ' ' << p.densityBytes << ' ' << p.colorBytes << '\n';
            return WorkResult{p.active, p.densityBytes + p.colorBytes};
        },
        1);
    Phases p;
    std::ifstream(phasesFile) >> p.open >> p.build >> p.color >> p.write >> p.active >>
        p.densityBytes >> p.colorBytes;

    const std::string name = "VH-size stack " + std::to_string(nx) + "x" + std::to_string(ny) +
                             "x" + std::to_string(nz) + " RGB PNG";
    std::printf(
        "| input | step | time | Mvoxels/s | Mvoxels/s per core |\n|---|---|---|---|---|\n");
    auto row = [&](const char* step, double sec) {
        std::printf("| %s | %s | %s | %.1f | %.1f |\n", name.c_str(), step,
                    formatSeconds(sec).c_str(), voxels / sec / 1e6, voxels / sec / 1e6 / cores);
    };
    row("decode only, once (floor)", decode.medianSeconds);
    row("open (every slice's header)", p.open);
    row("density: decode (luma) + band + leaves", p.build);
    row("color: decode RGB + fill", p.color);
    row("write (density float, color half, blosc)", p.write);
    row("scanvdb convert --rgb, total", conv.medianSeconds);
    const double slabKiB = 2.0 * 8.0 * double(nx) * ny * sizeof(float) / 1024.0;
    const double overheadKiB = 100.0 * 1024.0;
    const double gridKiB = (p.densityBytes + p.colorBytes) / 1024.0;
    const double targetKiB = gridKiB + slabKiB + overheadKiB;
    std::printf("\n%d cores; active voxels %.0f (%.1f%%); grid memory: density %s + color %s\n",
                cores, p.active, 100.0 * p.active / voxels,
                formatMiB(p.densityBytes / 1024.0).c_str(),
                formatMiB(p.colorBytes / 1024.0).c_str());
    std::printf("peak RSS: decode only %s; convert %s against the target %s (grid %s + two "
                "slabs %s + fixed %s): %s\n",
                formatMiB(double(decode.peakRssKiB)).c_str(),
                formatMiB(double(conv.peakRssKiB)).c_str(), formatMiB(targetKiB).c_str(),
                formatMiB(gridKiB).c_str(), formatMiB(slabKiB).c_str(),
                formatMiB(overheadKiB).c_str(), conv.peakRssKiB <= targetKiB ? "met" : "missed");
    std::error_code ec;
    std::printf("output %s: %.0f MiB on disk\n", opt.vhOutput.c_str(),
                double(fs::file_size(opt.vhOutput, ec)) / (1024.0 * 1024.0));
    return 0;
}

} // namespace scanvdb::bench
