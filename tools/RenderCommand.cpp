/// @file RenderCommand.cpp
/// @brief `scanvdb render`: pictures of a density grid (slices, x-ray, MIP, iso-surfaces).

#include "Commands.h"
#include "OptionParsing.h"
#include "Progress.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappedFile.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/output/ImageWriter.h>
#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/FrameRange.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/render/SampleRun.h>
#include <scanvdb/render/Window.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/CoarseLevel.h>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace scanvdb::cli {

namespace {

struct RenderOptions {
    std::string input, output, grid, aov;
    render::Mode mode = render::Mode::Phong;
    std::optional<double> iso;
    double step = 0.5;
    render::Refine refine = render::Refine::Exact;
    render::March march = render::March::HddaRange;
    render::FilterKind filter = render::FilterKind::BSpline;
    render::GradientKind gradient = render::GradientKind::Auto;
    int fixedSteps = 256;
    bool normals8 = false, levelSet = false;
    std::string diffuse = "0.82,0.64,0.45", specular = "1,1,1", background = "0,0,0";
    double shininess = 40.0, ambient = 0.1;
    render::Projection camera = render::Projection::Orthographic;
    double rotate = 0.0, azimuth = 0.0, elevation = 0.0, zoom = 1.0;
    std::optional<double> fov, frame; ///< each for one projection only
    std::string eye, lookAt, up, size;
    int axis = 2;
    std::string window;
    std::optional<int> index;
    std::optional<double> at;
    bool stats = false;
    int frames = 1, fps = 10;
    std::string only; ///< A-B: frames A..B (from 0) of the animation
    std::vector<std::string> sweep;
    int threads = 0;
    int lod = 0; ///< coarse level of a preview (volume::coarseLevel)
    bool force = false;
};

render::Vec3d vec3(const std::string& text, const std::string& option) {
    const auto a = parseNumbers<3>(text, option);
    return render::Vec3d(a[0], a[1], a[2]);
}

render::Color3 color(const std::string& text, const std::string& option) {
    const auto a = parseNumbers<3>(text, option);
    for (double c : a) {
        if (c < 0.0)
            throw Error(option, "colour components must not be negative");
    }
    return render::Color3(float(a[0]), float(a[1]), float(a[2]));
}

/// R,G,B or R,G,B,A: colour components >= 0, alpha in [0, 1] (1 when not given).
std::array<float, 4> backgroundColour(const std::string& text, const std::string& option) {
    const bool withAlpha = std::count(text.begin(), text.end(), ',') == 3;
    std::array<float, 4> rgba{0.f, 0.f, 0.f, 1.f};
    if (withAlpha) {
        const auto a = parseNumbers<4>(text, option);
        if (!(a[3] >= 0.0 && a[3] <= 1.0))
            throw Error(option, "alpha must lie in [0, 1]");
        rgba[3] = float(a[3]);
    }
    const render::Color3 c = color(withAlpha ? text.substr(0, text.rfind(',')) : text, option);
    rgba[0] = c.x();
    rgba[1] = c.y();
    rgba[2] = c.z();
    return rgba;
}

render::CameraSettings cameraSettings(const RenderOptions& o) {
    render::CameraSettings c;
    c.projection = o.camera;
    if (!o.size.empty())
        std::tie(c.width, c.height) = parseSize(o.size, "--size");
    c.rotateDeg = o.rotate;
    c.azimuthDeg = o.azimuth;
    c.elevationDeg = o.elevation;
    c.zoom = o.zoom;
    // An option of the other projection would be ignored without a word: refuse it.
    const bool persp = o.camera == render::Projection::Perspective;
    if (o.fov && !persp)
        throw Error("--fov", "only applies to --camera persp");
    if (o.frame && persp)
        throw Error("--frame", "only applies to --camera ortho");
    if (o.fov)
        c.fovDeg = *o.fov;
    c.frame = o.frame;
    if (!o.eye.empty())
        c.eye = vec3(o.eye, "--eye");
    if (!o.lookAt.empty())
        c.lookAt = vec3(o.lookAt, "--lookat");
    if (!o.up.empty())
        c.up = vec3(o.up, "--up");
    return c;
}

render::RenderSettings renderSettings(const RenderOptions& o) {
    render::RenderSettings s;
    s.mode = o.mode;
    if (o.iso)
        s.iso.iso = float(*o.iso);
    s.iso.step = o.step;
    s.iso.refine = o.refine;
    s.iso.march = o.march;
    s.iso.fixedSteps = o.fixedSteps;
    s.iso.refineFilter = o.filter;
    s.gradient.kind = o.gradient;
    s.gradient.filter = s.iso.refineFilter;
    s.gradient.quantize8 = o.normals8;
    s.levelSet = o.levelSet;
    s.aovs = !o.aov.empty(); // the depth, point and normal planes only for the EXR that holds them
    s.phong.diffuse = color(o.diffuse, "--diffuse");
    s.phong.specular = color(o.specular, "--specular");
    s.phong.shininess = float(o.shininess);
    s.phong.ambient = float(o.ambient);
    s.background = backgroundColour(o.background, "--background");
    s.slice.axis = o.axis;
    if (!o.window.empty()) {
        if (s.mode != render::Mode::Slice && s.mode != render::Mode::XRay &&
            s.mode != render::Mode::Mip)
            throw Error("--window", "only applies to --mode slice, xray or mip");
        if (o.window.find(',') == std::string::npos) {
            s.window = render::windowPreset(o.window);
        } else {
            const auto lw = parseNumbers<2>(o.window, "--window");
            s.window = render::windowFromLevelWidth(lw[0], lw[1]);
        }
    }
    // Options of a kind of picture the mode does not make would be silently ignored.
    const bool shaded = s.mode == render::Mode::Normals || s.mode == render::Mode::Phong;
    if (o.levelSet && !render::isIsoMode(s.mode))
        throw Error("--levelset", "only applies to the iso-surface modes (iso, normals, phong)");
    if (o.gradient != render::GradientKind::Auto && !shaded)
        throw Error("--gradient", "only applies to --mode normals or phong, which shade normals");
    if (o.normals8 && (!shaded || o.gradient != render::GradientKind::HandFD))
        throw Error("--normals8", "only applies with --gradient handfd in --mode normals or phong");
    s.slice.index = o.index;
    s.slice.at = o.at;
    s.slice.pixelPerVoxel = o.size.empty();
    return s;
}

output::Matrix44 toArray(const openvdb::math::Mat4d& m) {
    output::Matrix44 a;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            a[4 * r + c] = m(r, c);
    return a;
}

output::CameraMatrices matrices(const render::Camera& camera) {
    return {toArray(camera.worldToCamera()), toArray(camera.worldToScreen()),
            toArray(camera.worldToNDC())};
}

/// --only A-B (or A): frames A..B of the animation, numbered from 0 like its files.
render::FrameRange frameRange(const std::string& text) {
    const std::size_t dash = text.find('-');
    auto number = [&](const std::string& part) {
        if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
            part.size() > 9)
            throw Error("--only", "'" + text + "' is not a frame range A-B (frames from 0)");
        return std::stoi(part);
    };
    render::FrameRange r;
    r.first = number(text.substr(0, dash));
    r.last = dash == std::string::npos ? r.first : number(text.substr(dash + 1));
    return r;
}

/// --only: the frames of the part, checked against the animation and the output name.
render::FrameRange partOfAnimation(const RenderOptions& o,
                                   const std::optional<render::Sweep>& sweep) {
    if (!sweep)
        throw Error("--only", "renders a part of an animation: give --frames N and --sweep");
    const render::FrameRange range = frameRange(o.only);
    render::checkFrameRange(range, *sweep);
    if (!output::isFramePattern(o.output))
        throw Error(o.output, "a part of an animation is written as numbered frames: use a "
                              "name with '#' (frame_####.png), then `scanvdb gif`");
    return range;
}

void run(const RenderOptions& o) {
    const render::CameraSettings cam = cameraSettings(o);
    render::RenderSettings settings = renderSettings(o);
    std::optional<render::Sweep> sweep;
    std::optional<render::FrameRange> range;
    if (!o.sweep.empty()) {
        if (o.frames < 2)
            throw Error("--sweep", "needs --frames N with N >= 2 (a sweep of one frame is a "
                                   "single picture)");
        render::Sweep s;
        s.parameter = render::kSweepParameterNames.parse(o.sweep[0]);
        const auto ab = parseNumbers<2>(o.sweep[1], "--sweep");
        s.from = ab[0];
        s.to = ab[1];
        s.frames = o.frames;
        render::checkSweep(s, settings.mode);
        sweep = s;
    } else if (o.frames > 1) {
        throw Error("--frames", "several frames need --sweep iso A,B or --sweep azimuth A,B");
    }
    if (sweep && !o.aov.empty())
        throw Error("--aov", "AOVs are written for single pictures only");
    if (!o.only.empty())
        range = partOfAnimation(o, sweep);
    if (sweep && !output::isFramePattern(o.output) &&
        std::filesystem::path(o.output).extension() != ".gif")
        throw Error(o.output, "an animation needs a .gif file or a name with '#' (frame_###.png)");
    // Claim every output before any work; they appear together at the end, or not at all.
    core::OutputSet outputs(o.force);
    outputs.protectInput(o.input);
    std::unique_ptr<output::AnimationWriter> animation;
    core::PendingOutput* imageOut = nullptr;
    core::PendingOutput* aovOut = nullptr;
    if (sweep) {
        if (!range)
            range = render::allFrames(*sweep);
        animation = std::make_unique<output::AnimationWriter>(outputs, o.output, range->count(),
                                                              o.fps, range->first);
    } else {
        output::requireImageFormat(o.output);
        if (!o.aov.empty())
            output::requireAovFormat(o.aov);
        imageOut = &outputs.add(o.output);
        if (!o.aov.empty())
            aovOut = &outputs.add(o.aov);
    }
    // A size the format cannot hold is refused before any work; without --size a slice has
    // one pixel per voxel, known only from the grid, and the writer checks it then.
    if (!o.size.empty())
        output::requireImageSize(o.output, cam.width, cam.height);

    // Wall time of each part, for --stats (the process start before this is the caller's to
    // measure: scanvdb_bench render reports it).
    using Clock = std::chrono::steady_clock;
    const Clock::time_point runStart = Clock::now();
    auto since = [](Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    };
    // A coarse copy reads every voxel: then all now (a delayed read of every leaf would leave
    // every page of the file's mapping in the resident set as well).
    const store::LeafLoading loading =
        o.lod > 0 ? store::LeafLoading::Now : store::LeafLoading::WhenTouched;
    store::FloatGridRead read = store::readVdbFloatGrid(o.input, o.grid, loading);
    const bool leavesOnDisk = read.range && loading == store::LeafLoading::WhenTouched;
    openvdb::FloatGrid::Ptr grid = std::move(read.grid);
    if (grid->empty() || grid->activeVoxelCount() == 0)
        throw Error(o.input, "grid '" + grid->getName() + "' is empty: nothing to render");
    // The scene names the grid in its errors (e.g. a frustum transform); say which file, too.
    const double readSeconds = since(runStart);
    const Clock::time_point sceneStart = Clock::now();
    // A preview frames the volume as the full-resolution picture does.
    render::SceneOptions sceneOptions;
    sceneOptions.valueRange = read.range; // the file's trusted record: no pass over the voxels
    if (o.lod > 0) {
        sceneOptions.framing =
            render::voxelWorldBounds(grid->transform(), grid->evalActiveVoxelBoundingBox());
        grid = volume::coarseLevel(grid, o.lod); // takes the full-resolution tree
        sceneOptions.valueRange.reset();         // averages have a range of their own
    }
    std::unique_ptr<render::VolumeScene> scenePtr;
    try {
        scenePtr = std::make_unique<render::VolumeScene>(grid, sceneOptions);
    } catch (const Error& e) {
        throw Error(o.input, e.what());
    }
    const render::VolumeScene& scene = *scenePtr;
    const double sceneSeconds = since(sceneStart);
    render::routeLevelSet(settings, scene, o.iso.has_value());

    if (render::isIsoMode(settings.mode)) {
        auto warnRange = [&](double iso) {
            if (iso < scene.minValue() || iso > scene.maxValue())
                std::cerr << "scanvdb: warning: iso-value " << iso << " is outside the grid's "
                          << "value range [" << scene.minValue() << ", " << scene.maxValue()
                          << "]: the picture will be empty\n";
        };
        if (sweep && sweep->parameter == render::Sweep::Parameter::Iso) {
            warnRange(std::min(sweep->from, sweep->to));
            if (sweep->to != sweep->from)
                warnRange(std::max(sweep->from, sweep->to));
        } else {
            warnRange(settings.iso.iso);
        }
    }

    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, std::size_t(o.threads));

    // The bar appears only for renders that last: a short one would just flicker.
    ProgressBar bar("render");
    const auto start = std::chrono::steady_clock::now();
    // A grid whose leaves stay on disk is decoded from OpenVDB's mapping of the file as rays
    // reach it; those pages are the file's, in the page cache, but count in this process's
    // resident set until let go (every quarter second; the progress calls are serial).
    double released = 0.0;
    const render::ProgressFn progress = [&](double f) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (s > 0.5)
            bar.update(long(f * 1000.0), 1000);
        if (leavesOnDisk && s - released > 0.25) {
            core::releaseMappedPages(o.input);
            released = s;
        }
    };

    render::RenderStats stats;
    Clock::time_point writeStart = Clock::now(); // an animation writes as it renders
    if (sweep) {
        render::renderFrames(
            scene, cam, settings, *sweep, *range,
            [&animation](int, const render::Film& film) { animation->add(film); }, &stats,
            progress);
        animation->finish();
    } else {
        const render::Camera camera(cam, scene.framingBounds());
        const render::Film film = render::renderImage(scene, camera, settings, &stats, progress);
        writeStart = Clock::now();
        const output::CameraMatrices m = matrices(camera);
        const bool slice = settings.mode == render::Mode::Slice;
        output::writeImage(*imageOut, film, slice ? nullptr : &m);
        if (aovOut)
            output::writeAovExr(*aovOut, film, m);
    }
    outputs.commit();
    const double writeSeconds = since(writeStart), runSeconds = since(runStart);
    if (o.stats) {
        // Coefficients only where the render made them: null for a mode that never does.
        nlohmann::json superBlocks = nullptr, superBlocksBuilt = nullptr, bsplineMiB = nullptr;
        if (const render::BSplineCoefficients* c = scene.bsplineCoefficientsIfMade()) {
            superBlocks = c->superBlocks();
            superBlocksBuilt = c->builtSuperBlocks();
            bsplineMiB = double(c->bytes()) / (1 << 20);
        }
        // Leaves decoded: all of them for an eager read, those the render reached for a lazy one.
        const std::size_t leaves = scene.grid().tree().leafCount();
        const std::size_t decoded = render::leavesInMemory(scene.grid().tree());
        const nlohmann::json j = {{"rays", stats.rays},
                                  {"hits", stats.hits},
                                  {"entered_inside", stats.enteredInside},
                                  {"samples", stats.samples},
                                  {"zero_gradients", stats.zeroGradients},
                                  {"hit_samples", stats.hitSamples},
                                  {"skipped_rays", stats.skippedRays},
                                  {"block_steps", stats.march.blockSteps},
                                  {"subblock_steps", stats.march.subBlockSteps},
                                  {"cubic_samples", stats.march.cubicSamples},
                                  {"cubic_loads", stats.march.cubicLoads},
                                  {"read_s", readSeconds},
                                  {"scene_s", sceneSeconds},
                                  {"setup_s", stats.setupSeconds},
                                  {"trace_s", stats.traceSeconds},
                                  {"bspline_superblocks", superBlocks},
                                  {"bspline_superblocks_built", superBlocksBuilt},
                                  {"bspline_mib", bsplineMiB},
                                  {"table_mib", double(scene.tableBytes()) / (1 << 20)},
                                  {"leaves", leaves},
                                  {"leaves_decoded", decoded},
                                  {"write_s", writeSeconds},
                                  {"run_s", runSeconds},
                                  {"mrays_per_s", stats.mraysPerSecond()},
                                  {"samples_per_ray", stats.samplesPerRay()},
                                  {"mode", render::kModeNames.name(o.mode)},
                                  {"simd", render::sampleRunTarget()},
                                  {"frames", range ? range->count() : 1}};
        std::cerr << j.dump() << "\n";
    }
}

} // namespace

void addRenderCommand(CLI::App& app) {
    auto opts = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand(
        "render", "Render a density grid: slice, x-ray, MIP or an iso-surface (white, normals, "
                  "Phong with a headlight)");
    cmd->footer(
        "Example:\n  scanvdb render head.vdb -o head.png --iso 0.3 --azimuth 30 "
        "--elevation 15 --size 800x800\n  scanvdb render head.vdb -o spin.gif "
        "--frames 36 --sweep azimuth 0,350\n  scanvdb render head.vdb -o spin_####.png "
        "--frames 36 --sweep azimuth 0,350 --only 0-17\n  scanvdb render head.vdb -o slice.png "
        "--mode slice --axis z --index 40");
    RenderOptions& o = *opts;

    cmd->add_option("input", o.input, "Input .vdb file")->required();
    cmd->add_option("-o,--output", o.output,
                    "Output picture (.png .exr .tif .jpg .gif); for an animation a .gif or a "
                    "name with # (frame_###.png)")
        ->required();
    cmd->add_option("--grid", o.grid,
                    "Float grid to render (default: density, else the first "
                    "float grid; vector grids are skipped; a level set is "
                    "traced at its zero crossing)");
    addEnumOption(cmd, "--mode", o.mode, render::kModeNames, "What to show");

    cmd->add_option("--iso", o.iso, "Iso-value (default 0.5; 0 for a level set)")->check(kFinite);
    cmd->add_option("--step", o.step, "March step in voxels (iso, x-ray and MIP)")
        ->check(numberIn(0.01, 16.0))
        ->capture_default_str();
    addEnumOption(cmd, "--refine", o.refine, render::kRefineNames, "Crossing refinement");
    addEnumOption(cmd, "--march", o.march, render::kMarchNames,
                  "Space skipping: fixed steps, HDDA over active nodes, or HDDA over value ranges");
    cmd->add_option("--fixed-steps", o.fixedSteps, "Steps across the box for --march fixed")
        ->check(CLI::Range(2, 1 << 20))
        ->capture_default_str();
    addEnumOption(cmd, "--filter", o.filter, render::kFilterNames,
                  "Reconstruction filter of the surface and normals");
    addEnumOption(cmd, "--gradient", o.gradient, render::kGradientNames, "Normal operator");
    cmd->add_flag("--normals8", o.normals8,
                  "With --gradient handfd: store normals in 8 bits (docs/ORIGINS.md)");
    cmd->add_flag("--levelset", o.levelSet,
                  "Trace a level set rebuilt from the iso-surface (OpenVDB's intersector)");

    cmd->add_option("--diffuse", o.diffuse, "Phong diffuse colour R,G,B")
        ->check(kVec3)
        ->capture_default_str();
    cmd->add_option("--specular", o.specular, "Phong specular colour R,G,B")
        ->check(kVec3)
        ->capture_default_str();
    cmd->add_option("--shininess", o.shininess, "Phong exponent")
        ->check(numberIn(0.0, 10000.0))
        ->capture_default_str();
    cmd->add_option("--ambient", o.ambient, "Ambient fraction of the diffuse colour")
        ->check(numberIn(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("--background", o.background,
                    "Colour of the pixels whose ray misses, R,G,B or R,G,B,A (alpha 0: "
                    "transparent in .png, .exr and .tif)")
        ->type_name("R,G,B[,A]")
        ->capture_default_str();

    addEnumOption(cmd, "--camera", o.camera, render::kProjectionNames, "Projection");
    cmd->add_option("--size", o.size, "Image size (default 512x512; slices: one pixel per voxel)")
        ->check(kSize);
    cmd->add_option("--rotate", o.rotate, "Turn the volume about the vertical z axis (degrees)")
        ->check(kFinite)
        ->capture_default_str();
    cmd->add_option("--azimuth", o.azimuth,
                    "Orbit about z; 0 looks along +y, 90 along -x (degrees)")
        ->check(kFinite)
        ->capture_default_str();
    cmd->add_option("--elevation", o.elevation, "Orbit up (degrees, |e| < 90)")
        ->check(numberIn(-89.99, 89.99))
        ->capture_default_str();
    cmd->add_option("--zoom", o.zoom, "Magnification")
        ->check(numberIn(1e-3, 1e3))
        ->capture_default_str();
    cmd->add_option("--frame", o.frame,
                    "Frame width of --camera ortho (world units; default: fits the box)")
        ->check(kPositive);
    std::ostringstream defaultFov; // the camera's own default, shown in the help
    defaultFov << render::CameraSettings{}.fovDeg;
    cmd->add_option("--fov", o.fov, "Vertical field of view of --camera persp (degrees)")
        ->check(kFinite)
        ->default_str(defaultFov.str());
    cmd->add_option("--eye", o.eye, "Eye position X,Y,Z (world)")->check(kVec3);
    cmd->add_option("--lookat", o.lookAt, "Point looked at X,Y,Z (default: box centre)")
        ->check(kVec3);
    cmd->add_option("--up", o.up, "Up vector X,Y,Z (default 0,0,1)")->check(kVec3);

    cmd->add_option_function<std::string>(
           "--axis", [&o](const std::string& a) { o.axis = a == "x"   ? 0
                                                           : a == "y" ? 1
                                                                      : 2; },
           "Slice axis")
        ->check(CLI::IsMember({"x", "y", "z"}))
        ->default_str("z");
    auto* index = cmd->add_option(
        "--index", o.index, "Slice index (index space; default: the middle of the active box)");
    cmd->add_option("--at", o.at, "Slice at this world coordinate")
        ->check(kFinite)
        ->excludes(index);

    cmd->add_option("--aov", o.aov,
                    "Also write R,G,B,A,Z,P,N and the camera matrices to this .exr");
    cmd->add_option("--window", o.window,
                    "Slice, x-ray and MIP grey: LEVEL,WIDTH in the data's units "
                    "(HU for CT) or a preset: bone, soft, lung, brain");
    cmd->add_flag("--stats", o.stats, "Print one JSON line of render statistics on stderr");
    cmd->add_option("--frames", o.frames, "Frames of an animation")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    cmd->add_option("--only", o.only,
                    "Render only frames A-B (from 0, as the files are numbered) of the "
                    "--frames N animation, to numbered files: each as in a whole run, so "
                    "parts rendered apart make one sequence (docs/SCALE.md)");
    cmd->add_option("--sweep", o.sweep, "Animate: 'iso A,B' or 'azimuth A,B'")->expected(2);
    cmd->add_option("--fps", o.fps, "Frames per second of an animated GIF")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    cmd->add_option("--lod", o.lod,
                    "Preview: render the coarse level N of the grid (voxels 2^N as large, an "
                    "8^N-th of them; OpenVDB's MultiResGrid)")
        ->check(CLI::Range(0, volume::kMaxCoarseLevel))
        ->capture_default_str();
    cmd->add_option("--threads", o.threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    cmd->add_flag("--force", o.force, "Overwrite existing outputs");

    cmd->callback([opts]() { run(*opts); });
}

} // namespace scanvdb::cli
