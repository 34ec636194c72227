/// @file RenderBench.cpp
/// @brief `scanvdb_bench render`: iso-surface trace throughput on the MRI head against
/// OpenVDB's own renderer (vdb_tool -iso2ls, then vdb_render), side by side in one run.
///
/// Both render the same orthographic camera (scanvdb's default view: its eye, look-at point,
/// up vector and frame width are handed to vdb_render) at the same resolution. Trace time is
/// the tracing loop alone on both sides: RenderStats::traceSeconds for scanvdb, and for
/// vdb_render the time it prints with -v around its ray-tracing call (after the file is read,
/// before the image is written). Wall time is what a loaded machine gives; CPU time (getrusage
/// over the loop) says how much of a core the work took, which other users cannot inflate.

#include "BenchCommands.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/output/ImageWriter.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/render/TileSpans.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/GridBuilder.h>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <regex>
#include <sstream>
#include <vector>

namespace scanvdb::bench {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

/// User plus system CPU seconds of this process so far (all threads).
double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

struct CommandResult {
    int rc = -1;
    std::string output;
    double wallSeconds = 0.0;
};

CommandResult runCommand(const std::string& command) {
    CommandResult r;
    const auto start = Clock::now();
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buf;
    while (size_t n = fread(buf.data(), 1, buf.size(), pipe))
        r.output.append(buf.data(), n);
    r.rc = pclose(pipe);
    r.wallSeconds = seconds(start);
    return r;
}

std::string vec(const openvdb::Vec3d& v) {
    std::ostringstream os;
    os << std::setprecision(17) << v.x() << "," << v.y() << "," << v.z();
    return os.str();
}

std::string fmt(double v, int precision = 3) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(precision) << v;
    return os.str();
}

/// One measured configuration of scanvdb's renderer.
struct Run {
    render::RenderStats stats;
    double traceSeconds = 0.0; ///< median wall time of the tracing loop
    double cpuSeconds = 0.0;   ///< CPU time of that run's loop
    render::Film film;
};

Run renderRepeated(const render::VolumeScene& scene, const render::Camera& camera,
                   const render::RenderSettings& settings, int threads, int repeats) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(threads));
    std::vector<double> wall, cpu;
    Run run;
    for (int i = 0; i < std::max(1, repeats); ++i) {
        render::RenderStats stats;
        const double c0 = cpuSeconds();
        run.film = render::renderImage(scene, camera, settings, &stats);
        cpu.push_back(cpuSeconds() - c0);
        wall.push_back(stats.traceSeconds);
        run.stats = stats;
    }
    run.traceSeconds = median(wall);
    run.cpuSeconds = median(cpu);
    return run;
}

bool sameFilm(const render::Film& a, const render::Film& b) {
    if (a.width() != b.width() || a.height() != b.height())
        return false;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < 4; ++c)
                if (a.rgba(x, y)[c] != b.rgba(x, y)[c])
                    return false;
    return true;
}

/// vdb_render's -v trace time: the "completed in" line after "ray-tracing".
double peerTraceSeconds(const std::string& output) {
    const auto pos = output.find("ray-tracing");
    if (pos == std::string::npos)
        return -1.0;
    std::smatch m;
    const std::string rest = output.substr(pos);
    if (!std::regex_search(rest, m, std::regex("completed in ([0-9.eE+-]+) sec")))
        return -1.0;
    return std::stod(m[1].str());
}

/// vdb_render on @a camera's view of the level set @a ls (its -fov is horizontal: the views
/// here are square, where it equals scanvdb's vertical one).
std::string peerCommand(const render::Camera& camera, const render::CameraSettings& cs,
                        const fs::path& ls, const fs::path& out) {
    std::ostringstream cmd;
    cmd << "vdb_render " << ls.string() << " " << out.string() << " -res " << cs.width << "x"
        << cs.height << " -translate " << vec(camera.eye()) << " -lookat "
        << vec(camera.eye() + camera.forward()) << " -up " << vec(camera.up())
        << std::setprecision(17);
    if (camera.projection() == render::Projection::Orthographic)
        cmd << " -camera ortho -frame " << camera.frameWidth();
    else
        cmd << " -camera persp -fov " << cs.fovDeg;
    cmd << " -shader diffuse -v -cpus ";
    return cmd.str();
}

/// Median trace seconds of @a command (from peerCommand()) at @a threads, or -1 with the
/// failure in @a note.
double peerTrace(const std::string& command, int threads, int repeats, std::string& note) {
    std::vector<double> times;
    for (int i = 0; i < std::max(1, repeats); ++i) {
        const CommandResult rr = runCommand(command + std::to_string(threads));
        const double t = rr.rc == 0 ? peerTraceSeconds(rr.output) : -1.0;
        if (t <= 0.0) {
            note = "vdb_render failed: " + rr.output.substr(0, 300);
            return -1.0;
        }
        times.push_back(t);
    }
    return median(times);
}

/// One camera of the views table.
struct View {
    const char* name;
    double azimuth, elevation;
    render::Projection projection;
    int size;
};

/// The head from three directions, orthographic and perspective, at two sizes: scanvdb at 1
/// and 2 threads against vdb_render on the same camera (when @a ls is given).
void reportViews(const render::VolumeScene& scene, const render::RenderSettings& settings,
                 const RenderBenchOptions& o, const fs::path* ls) {
    std::vector<View> views;
    for (int size : {512, 1024})
        for (render::Projection p :
             {render::Projection::Orthographic, render::Projection::Perspective})
            for (const View& v : {View{"face", 0.0, 0.0, p, size}, View{"side", 90.0, 0.0, p, size},
                                  View{"oblique", 35.0, 25.0, p, size}})
                views.push_back(v);
    std::cout << "\n### Views (phong, iso " << o.iso << ", median of " << o.repeats
              << ")\n\n| view | camera | size | hits | scanvdb Mrays/s 1 thread | 2 threads | "
                 "2 / 1 | vdb_render 1 thread | 2 threads | scanvdb / peer 1 thread | "
                 "2 threads |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const View& v : views) {
        render::CameraSettings cs;
        cs.width = cs.height = v.size;
        cs.azimuthDeg = v.azimuth;
        cs.elevationDeg = v.elevation;
        cs.projection = v.projection;
        const render::Camera camera(cs, scene.worldBounds());
        const double rays = double(cs.width) * double(cs.height);
        const Run r1 = renderRepeated(scene, camera, settings, 1, o.repeats);
        const Run r2 = renderRepeated(scene, camera, settings, 2, o.repeats);
        const double m1 = rays / r1.traceSeconds * 1e-6, m2 = rays / r2.traceSeconds * 1e-6;
        double p1 = -1.0, p2 = -1.0;
        std::string note;
        if (ls) {
            const std::string cmd =
                peerCommand(camera, cs, *ls, fs::path(o.workDir) / "peer-view.png");
            p1 = peerTrace(cmd, 1, o.repeats, note);
            p2 = peerTrace(cmd, 2, o.repeats, note);
        }
        auto rate = [&](double t) { return t > 0.0 ? fmt(rays / t * 1e-6, 2) : std::string("-"); };
        auto ratio = [&](double t, double ours) {
            return t > 0.0 ? fmt(t / ours, 1) + "x" : std::string("-");
        };
        std::cout << "| " << v.name << " | " << render::kProjectionNames.name(v.projection) << " | "
                  << v.size << " | " << r1.stats.hits << " | " << fmt(m1, 2) << " | " << fmt(m2, 2)
                  << " | " << fmt(m2 / m1, 2) << " | " << rate(p1) << " | " << rate(p2) << " | "
                  << ratio(p1, r1.traceSeconds) << " | " << ratio(p2, r2.traceSeconds) << " |\n";
        if (!note.empty())
            std::cout << "\nPeer: " << note << "\n";
    }
}

/// X-ray and MIP of the face view: samples per second (they sample every voxel cell the ray
/// crosses in the active box, at the march step).
void reportMarchModes(const render::VolumeScene& scene, const render::RenderSettings& settings,
                      const RenderBenchOptions& o) {
    render::CameraSettings cs;
    cs.width = o.width;
    cs.height = o.height;
    const render::Camera camera(cs, scene.worldBounds());
    std::cout
        << "\n### X-ray and MIP (" << o.width << "x" << o.height << ", face, step "
        << settings.iso.step
        << " voxel)\n\n| mode | threads | trace s | "
           "Msamples/s | Msamples/s per core | samples/ray |\n|---|---:|---:|---:|---:|---:|\n";
    for (render::Mode mode : {render::Mode::XRay, render::Mode::Mip}) {
        render::RenderSettings rs = settings;
        rs.mode = mode;
        for (int threads : o.threads) {
            const Run r = renderRepeated(scene, camera, rs, threads, o.repeats);
            const double ms = double(r.stats.samples) / r.traceSeconds * 1e-6;
            std::cout << "| " << render::kModeNames.name(mode) << " | " << threads << " | "
                      << fmt(r.traceSeconds, 4) << " | " << fmt(ms, 1) << " | "
                      << fmt(ms / threads, 1) << " | " << fmt(r.stats.samplesPerRay(), 1) << " |\n";
        }
    }
}

/// How alike the rays of a packet are: what a tracer that steps the N x N rays of a packet
/// together (one walk, or one SIMD lane per ray) could save at most. Each pixel of @a camera's
/// view is traced alone, as renderImage() traces it (tile bounds on, one thread), and its work
/// counted; per packet, lockstep costs the most any of its rays takes. So Σ work / Σ (N^2 x
/// max) is the fraction of lanes a lockstep packet keeps busy, and Σ work / Σ max the most
/// that sharing that step across the packet can save (a shared walk visits at least the
/// blocks its busiest ray does).
void reportCoherence(const render::VolumeScene& scene, const render::Camera& camera,
                     const render::RenderSettings& settings) {
    const render::TileSpans spans(scene, camera, settings.iso.iso);
    render::PixelContext ctx(scene, camera, settings);
    if (!ctx.isoIntersector())
        return; // an iso-value outside the grid's values: nothing is traced
    ctx.setTileSpans(settings.tileSpans ? &spans : nullptr);
    const int w = ctx.width(), h = ctx.height();
    struct Work {
        std::uint64_t blocks = 0, subBlocks = 0, samples = 0;
    };
    std::vector<Work> work(std::size_t(w) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const render::MarchCounts before = ctx.isoIntersector()->counts();
            render::RenderStats st;
            render::shadePixel(ctx, x + 0.5, y + 0.5, &st);
            const render::MarchCounts& after = ctx.isoIntersector()->counts();
            work[std::size_t(y) * std::size_t(w) + std::size_t(x)] = {
                after.blockSteps - before.blockSteps, after.subBlockSteps - before.subBlockSteps,
                st.samples};
        }
    std::cout << "\n### Packet coherence (face view, " << w << "x" << h
              << ", 1 thread)\n\n| packet | lanes busy: block steps | sub-block steps | samples "
                 "| most a shared step saves: block steps | sub-block steps | samples |\n"
                 "|---|---:|---:|---:|---:|---:|---:|\n";
    for (int n : {2, 4}) {
        double sum[3] = {0, 0, 0}, max[3] = {0, 0, 0};
        for (int y0 = 0; y0 + n <= h; y0 += n)
            for (int x0 = 0; x0 + n <= w; x0 += n) {
                double most[3] = {0, 0, 0};
                for (int y = y0; y < y0 + n; ++y)
                    for (int x = x0; x < x0 + n; ++x) {
                        const Work& k = work[std::size_t(y) * std::size_t(w) + std::size_t(x)];
                        const double v[3] = {double(k.blocks), double(k.subBlocks),
                                             double(k.samples)};
                        for (int i = 0; i < 3; ++i) {
                            sum[i] += v[i];
                            most[i] = std::max(most[i], v[i]);
                        }
                    }
                for (int i = 0; i < 3; ++i)
                    max[i] += most[i];
            }
        std::cout << "| " << n << "x" << n;
        for (int i = 0; i < 3; ++i)
            std::cout << " | " << fmt(sum[i] / std::max(1.0, double(n * n) * max[i]), 2);
        for (int i = 0; i < 3; ++i)
            std::cout << " | " << fmt(sum[i] / std::max(1.0, max[i]), 2) << "x";
        std::cout << " |\n";
    }
}

/// The smoothing filter (--filter smooth, with its own normal) against the default on the face
/// view: how far behind the default's hits its hits lie, in voxels of the smallest edge, over
/// the pixels both hit (docs/RENDER.md quotes this for the MRI head).
void reportSmoothing(const render::VolumeScene& scene, const render::Camera& camera,
                     const render::Film& defaultFilm, const render::RenderSettings& settings) {
    render::RenderSettings smooth = settings;
    smooth.iso.refineFilter = render::FilterKind::Smooth;
    smooth.gradient.filter = render::FilterKind::Smooth;
    const render::Film film = render::renderImage(scene, camera, smooth);
    const openvdb::Vec3d voxel = scene.grid().voxelSize();
    const double unit = std::min({voxel.x(), voxel.y(), voxel.z()});
    std::vector<double> behind;
    std::size_t onlyOne = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const bool a = defaultFilm.hit(x, y), b = film.hit(x, y);
            onlyOne += a != b;
            if (a && b)
                behind.push_back((film.get(x, y).z - defaultFilm.get(x, y).z) / unit);
        }
    const double middle = median(behind);
    const auto farther =
        std::count_if(behind.begin(), behind.end(), [](double d) { return std::abs(d) > 1.0; });
    std::cout
        << "\nThe smoothing filter (`--filter smooth`) against the default, face view: of the "
        << behind.size() << " pixels both hit, its hits lie a median " << fmt(middle, 2)
        << " voxel behind the default's, and "
        << fmt(100.0 * double(farther) / double(std::max<std::size_t>(1, behind.size())), 1)
        << "% of them more than a voxel away; " << onlyOne << " pixels hit in one only.\n";
}

/// `scanvdb render` as a user runs it, process start to PNG written, with its parts from
/// --stats; the start (loading the shared libraries) is the wall time outside the run.
void reportEndToEnd(const fs::path& vdbPath, const RenderBenchOptions& o,
                    double peerPerIsoSeconds) {
    const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path() / "scanvdb";
    std::ostringstream cmd;
    cmd << exe.string() << " render " << vdbPath.string() << " -o "
        << (fs::path(o.workDir) / "e2e.png").string() << " --iso " << o.iso << " --size " << o.width
        << "x" << o.height << " --force --stats";
    std::vector<double> wall, read, scene, setup, trace, write, run;
    for (int i = 0; i < std::max(3, o.repeats); ++i) {
        const CommandResult r = runCommand(cmd.str());
        const auto line = r.output.rfind('{');
        if (r.rc != 0 || line == std::string::npos) {
            std::cout << "\nEnd to end: scanvdb render failed: " << r.output.substr(0, 300) << "\n";
            return;
        }
        const nlohmann::json j = nlohmann::json::parse(r.output.substr(line));
        wall.push_back(r.wallSeconds);
        read.push_back(j["read_s"]);
        scene.push_back(j["scene_s"]);
        setup.push_back(j["setup_s"]);
        trace.push_back(j["trace_s"]);
        write.push_back(j["write_s"]);
        run.push_back(j["run_s"]);
    }
    std::vector<double> start(wall.size());
    for (size_t i = 0; i < wall.size(); ++i)
        start[i] = wall[i] - run[i];
    std::cout << "\n### End to end (" << wall.size() << " runs, median)\n\n    " << cmd.str()
              << "\n\n| part | seconds |\n|---|---:|\n"
              << "| process start and exit (shared libraries, options) | " << fmt(median(start), 3)
              << " |\n"
              << "| read the .vdb | " << fmt(median(read), 3) << " |\n"
              << "| scene build (bounds; the rest is built on first use) | "
              << fmt(median(scene), 3) << " |\n"
              << "| render set-up (noise estimate, contexts, film) | " << fmt(median(setup), 3)
              << " |\n"
              << "| trace (with the first-use builds of coefficients and tables) | "
              << fmt(median(trace), 3) << " |\n"
              << "| encode and write the PNG | " << fmt(median(write), 3) << " |\n"
              << "| **total (wall)** | **" << fmt(median(wall), 3) << "** |\n";
    if (peerPerIsoSeconds > 0.0) {
        std::cout << "\nA new iso-value: the peer's `vdb_tool -iso2ls` plus `vdb_render` take "
                  << fmt(peerPerIsoSeconds, 3) << " s wall, "
                  << fmt(peerPerIsoSeconds / median(wall), 1) << "x scanvdb's whole run.\n";
    }
}

openvdb::FloatGrid::Ptr loadHead(const RenderBenchOptions& o, fs::path& vdbPath) {
    if (!o.vdb.empty()) {
        vdbPath = o.vdb;
        return store::findFloatGrid(store::readVdb(vdbPath), "", vdbPath);
    }
    // What `scanvdb convert head.den -o head.vdb` builds: [0,1] values, the automatic band.
    io::SourceOptions so;
    so.inputs = {o.head};
    auto source = io::openSource(so);
    volume::BuildOptions build;
    build.mapping = volume::defaultMapping(source->info().type);
    build.lower = volume::automaticLowerBound(source->info().type, true);
    openvdb::FloatGrid::Ptr grid = volume::buildGrid(*source, build);
    vdbPath = fs::path(o.workDir) / "head.vdb";
    store::VdbWriteOptions wo;
    wo.overwrite = true;
    store::writeVdb(vdbPath, {grid}, openvdb::MetaMap(), wo);
    return grid;
}

} // namespace

int runRenderBench(const RenderBenchOptions& o) {
    fs::create_directories(o.workDir);
    fs::path vdbPath;
    openvdb::FloatGrid::Ptr grid = loadHead(o, vdbPath);

    // The scene's one-time build (bounds, block and sub-block ranges), median of 5.
    std::vector<double> builds;
    for (int i = 0; i < 5; ++i) {
        const auto start = Clock::now();
        const render::VolumeScene probe(grid);
        builds.push_back(seconds(start));
    }
    const double buildSeconds = median(builds);
    const render::VolumeScene scene(grid);

    render::CameraSettings cs;
    cs.width = o.width;
    cs.height = o.height;
    const render::Camera camera(cs, scene.worldBounds());
    render::RenderSettings settings;
    settings.mode = render::Mode::Phong;
    settings.iso.iso = float(o.iso);

    std::cout << "## Render: scanvdb against vdb_render\n\n"
              << "Input " << vdbPath.string() << ", " << grid->activeVoxelCount()
              << " active voxels, iso " << o.iso << ", " << o.width << "x" << o.height
              << " phong, orthographic default camera; median of " << o.repeats << " runs.\n\n";

    std::cout << "| renderer | threads | rays | hits | trace s | Mrays/s | Mrays/s per core "
                 "(wall) | Mrays/s per CPU-s | samples/ray | ns per sample |\n"
              << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    std::vector<Run> runs;
    for (int threads : o.threads) {
        runs.push_back(renderRepeated(scene, camera, settings, threads, o.repeats));
        const Run& r = runs.back();
        const double rays = double(r.stats.rays);
        const double perRay = double(r.stats.samples) / std::max(1.0, rays);
        const double mrays = rays / r.traceSeconds * 1e-6;
        std::cout << "| scanvdb | " << threads << " | " << r.stats.rays << " | " << r.stats.hits
                  << " | " << fmt(r.traceSeconds, 4) << " | " << fmt(mrays, 2) << " | "
                  << fmt(mrays / threads, 2) << " | " << fmt(rays / r.cpuSeconds * 1e-6, 2) << " | "
                  << fmt(perRay, 1) << " | "
                  << fmt(r.cpuSeconds / std::max<double>(1.0, double(r.stats.samples)) * 1e9, 1)
                  << " |\n";
    }
    {
        // Where the time of a ray goes: what the march did per ray (IsoIntersector's counts,
        // the same for any thread count), beside the trace time per ray.
        const Run& r = runs.front();
        const double rays = std::max(1.0, double(r.stats.rays));
        const render::MarchCounts& m = r.stats.march;
        const double cubic = double(m.cubicSamples);
        std::cout << "\n| per ray (" << o.threads.front()
                  << " thread) | block steps | sub-block steps | march samples | cubic samples | "
                     "cubic block loads | ns of trace |\n|---|---:|---:|---:|---:|---:|---:|\n"
                  << "| all " << r.stats.rays << " rays | " << fmt(double(m.blockSteps) / rays, 2)
                  << " | " << fmt(double(m.subBlockSteps) / rays, 2) << " | "
                  << fmt((double(r.stats.samples) - cubic) / rays, 2) << " | "
                  << fmt(cubic / rays, 2) << " | " << fmt(double(m.cubicLoads) / rays, 2) << " | "
                  << fmt(r.traceSeconds / rays * 1e9, 0) << " |\n";
        // Hits and misses apart: a hit ray pays its march to the surface and the refinement.
        const double hits = std::max(1.0, double(r.stats.hits));
        const double misses = std::max(1.0, rays - double(r.stats.hits));
        std::cout << "\n| rays (" << o.threads.front()
                  << " thread) | count | samples per ray (march and cubic) | skipped by their "
                     "tile |\n|---|---:|---:|---:|\n"
                  << "| hit | " << r.stats.hits << " | "
                  << fmt(double(r.stats.hitSamples) / hits, 1) << " | 0 |\n"
                  << "| missed | " << r.stats.rays - r.stats.hits << " | "
                  << fmt(double(r.stats.samples - r.stats.hitSamples) / misses, 2) << " | "
                  << r.stats.skippedRays << " |\n";
    }
    {
        // The tile bounds against none, in this run: the same picture, the speed-up.
        render::RenderSettings unbounded = settings;
        unbounded.tileSpans = false;
        const Run plain = renderRepeated(scene, camera, unbounded, o.threads.front(), o.repeats);
        const Run& r = runs.front();
        const double rays = std::max(1.0, double(r.stats.rays));
        std::cout << "\nWithout tile bounds (RenderSettings::tileSpans off), " << o.threads.front()
                  << " thread: trace " << fmt(plain.traceSeconds, 4) << " s, "
                  << fmt(double(plain.stats.march.blockSteps) / rays, 2)
                  << " block steps per ray; with them " << fmt(r.traceSeconds, 4) << " s, "
                  << fmt(double(r.stats.march.blockSteps) / rays, 2) << ": "
                  << fmt(plain.traceSeconds / std::max(1e-12, r.traceSeconds), 2)
                  << "x. Same picture: " << (sameFilm(plain.film, r.film) ? "yes" : "NO") << ".\n";
    }
    bool identical = true;
    for (const Run& r : runs)
        identical = identical && sameFilm(r.film, runs.front().film);
    output::writeImage(fs::path(o.workDir) / "scanvdb.png", runs.front().film, true, nullptr);

    // The peer: a level set per iso-value, then its renderer on the same camera.
    std::vector<std::pair<int, double>> peer;
    double iso2lsSeconds = -1.0, peerPerIso = -1.0;
    std::string peerNote;
    const fs::path ls = fs::path(o.workDir) / "head_ls.vdb";
    if (o.peer) {
        std::ostringstream iso;
        iso << "vdb_tool -read " << vdbPath.string() << " -iso2ls iso=" << o.iso << " -write "
            << ls.string();
        const CommandResult ri = runCommand(iso.str());
        if (ri.rc != 0) {
            peerNote = "vdb_tool failed: " + ri.output.substr(0, 300);
        } else {
            iso2lsSeconds = ri.wallSeconds;
            const std::string cmd = peerCommand(camera, cs, ls, fs::path(o.workDir) / "peer.png");
            std::cout << "\nPeer commands:\n\n    " << iso.str() << "\n    " << cmd << "N\n";
            for (int threads : o.threads) {
                const double t = peerTrace(cmd, threads, o.repeats, peerNote);
                if (t > 0.0)
                    peer.emplace_back(threads, t);
            }
            // The peer's whole cost of a new iso-value: rebuild, then render (one thread each
            // way as it runs by default: all cores).
            const CommandResult rr = runCommand(cmd + "0");
            if (rr.rc == 0)
                peerPerIso = iso2lsSeconds + rr.wallSeconds;
        }
    }

    std::cout << "\n| renderer | threads | rays | trace s | Mrays/s | Mrays/s per core | "
                 "scanvdb / peer |\n|---|---:|---:|---:|---:|---:|---:|\n";
    const double rays = double(o.width) * double(o.height);
    for (const auto& [threads, t] : peer) {
        const Run* ours = nullptr;
        for (size_t i = 0; i < o.threads.size(); ++i)
            if (o.threads[i] == threads)
                ours = &runs[i];
        const double mrays = rays / t * 1e-6;
        std::cout << "| vdb_render (level set, diffuse) | " << threads << " | " << std::size_t(rays)
                  << " | " << fmt(t, 4) << " | " << fmt(mrays, 2) << " | "
                  << fmt(mrays / threads, 2) << " | "
                  << (ours ? fmt(t / ours->traceSeconds, 1) + "x" : std::string("-")) << " |\n";
    }
    if (iso2lsSeconds >= 0.0) {
        std::cout << "\nPeer per iso-value: vdb_tool -iso2ls (read, rebuild, write) "
                  << fmt(iso2lsSeconds, 3) << " s wall.\n";
    }
    if (!peerNote.empty())
        std::cout << "\nPeer: " << peerNote << "\n";

    // Changing the iso-value or the camera rebuilds nothing: only the trace runs again.
    render::RenderSettings newIso = settings;
    newIso.iso.iso = float(o.iso + 0.05);
    render::CameraSettings turned = cs;
    turned.azimuthDeg = 30.0;
    turned.elevationDeg = 15.0;
    const render::Camera newCamera(turned, scene.worldBounds());
    const int t1 = o.threads.front();
    const Run isoRun = renderRepeated(scene, camera, newIso, t1, o.repeats);
    const Run camRun = renderRepeated(scene, newCamera, settings, t1, o.repeats);
    std::cout << "\n| on the built scene (" << t1 << " thread) | seconds |\n|---|---:|\n"
              << "| VolumeScene build (once per grid) | " << fmt(buildSeconds, 4) << " |\n"
              << "| re-render, iso " << newIso.iso.iso << " | " << fmt(isoRun.traceSeconds, 4)
              << " |\n"
              << "| re-render, azimuth 30 elevation 15 | " << fmt(camRun.traceSeconds, 4) << " |\n";
    reportViews(scene, settings, o, iso2lsSeconds >= 0.0 ? &ls : nullptr);
    reportMarchModes(scene, settings, o);
    reportSmoothing(scene, camera, runs.front().film, settings);
    reportCoherence(scene, camera, settings);
    reportEndToEnd(vdbPath, o, peerPerIso);
    std::cout << "\nPictures for 1 and 2 threads identical: " << (identical ? "yes" : "NO")
              << "; images in " << o.workDir << " (scanvdb.png, peer.png).\n";
    return identical ? 0 : 1;
}

} // namespace scanvdb::bench
