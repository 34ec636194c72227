#include <scanvdb/render/FrameRange.h>
#include <scanvdb/render/Kernels.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/render/SampleRun.h>
#include <scanvdb/render/Window.h>

#include <scanvdb/core/Error.h>

#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

namespace scanvdb::render {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Grey in [0, 1] for @a v in the window, else over the scene's value range (0 for a constant
/// grid).
float greyOf(const VolumeScene& scene, const RenderSettings& settings, float v) {
    if (settings.window)
        return windowGrey(*settings.window, v);
    const float lo = scene.minValue(), hi = scene.maxValue();
    if (!(hi > lo))
        return 0.f;
    return std::clamp((v - lo) / (hi - lo), 0.f, 1.f);
}

void setGrey(PixelSample& s, float grey) {
    const float g = srgbToLinear(grey);
    s.rgba = {g, g, g, 1.f};
}

PixelSample background(const RenderSettings& settings) {
    PixelSample s;
    s.rgba = settings.background;
    s.z = kInf;
    return s;
}

bool isoInRange(const VolumeScene& scene, float iso) {
    return std::isfinite(iso) && iso >= scene.minValue() && iso <= scene.maxValue();
}

} // namespace

bool isIsoMode(Mode mode) {
    return mode == Mode::Iso || mode == Mode::Normals || mode == Mode::Phong;
}

void RenderStats::add(const RenderStats& o) {
    rays += o.rays;
    hits += o.hits;
    enteredInside += o.enteredInside;
    samples += o.samples;
    zeroGradients += o.zeroGradients;
    hitSamples += o.hitSamples;
    skippedRays += o.skippedRays;
    march.add(o.march);
    traceSeconds += o.traceSeconds;
    setupSeconds += o.setupSeconds;
}

namespace {

/// The slice index along @a axis that @a ss names (its index, its world coordinate, or the
/// middle of the active box). Throws ParameterError outside the grid.
int sliceIndex(const VolumeScene& scene, const SliceSettings& ss, int axis) {
    const openvdb::CoordBBox box = scene.indexBounds();
    const int lo = box.min()[axis], hi = box.max()[axis];
    if (ss.index) {
        if (*ss.index < lo || *ss.index > hi)
            throw ParameterError("index", "slice " + std::to_string(*ss.index) +
                                              " is outside the grid's index range " +
                                              std::to_string(lo) + ".." + std::to_string(hi));
        return *ss.index;
    }
    if (ss.at) {
        openvdb::Vec3d p = scene.worldBounds().getCenter();
        p[axis] = *ss.at;
        const double idx = scene.grid().transform().worldToIndex(p)[axis];
        if (!std::isfinite(idx) || idx < lo - 0.5 || idx > hi + 0.5) {
            std::ostringstream os;
            os << "world coordinate " << *ss.at << " is outside the grid along this axis";
            throw ParameterError("at", os.str());
        }
        return std::clamp(int(std::floor(idx + 0.5)), lo, hi);
    }
    return lo + (hi - lo) / 2;
}

/// True when every index axis runs along the world axis of the same number (mirrored or not):
/// index slices are then world planes.
bool axisAligned(const openvdb::math::Transform& xform) {
    const openvdb::Vec3d o = xform.indexToWorld(openvdb::Vec3d(0.0));
    for (int a = 0; a < 3; ++a) {
        openvdb::Vec3d e(0.0);
        e[a] = 1.0;
        const openvdb::Vec3d d = xform.indexToWorld(e) - o;
        for (int b = 0; b < 3; ++b)
            if (b != a && std::abs(d[b]) > 1e-9 * d.length())
                return false;
    }
    return true;
}

/// The world plane of an oblique grid (SliceSettings): which plane, and the world-aligned
/// raster over the world box of the active voxels.
void worldPlaneRaster(const VolumeScene& scene, const SliceSettings& ss,
                      PixelContext::SliceRaster& r) {
    const openvdb::BBoxd wb = scene.worldBounds();
    const openvdb::CoordBBox box = scene.indexBounds();
    const int w = r.axisW, u = r.axisU, v = r.axisV;
    r.world = true;
    if (ss.index) {
        r.slice = sliceIndex(scene, ss, w);
        const int lo = box.min()[w], n = box.max()[w] - lo + 1;
        r.plane = wb.min()[w] + (r.slice - lo + 0.5) * (wb.max()[w] - wb.min()[w]) / n;
    } else if (ss.at) {
        if (!(*ss.at >= wb.min()[w] && *ss.at <= wb.max()[w])) {
            std::ostringstream os;
            os << "world coordinate " << *ss.at << " is outside the grid along this axis";
            throw ParameterError("at", os.str());
        }
        r.plane = *ss.at;
    } else {
        r.slice = sliceIndex(scene, ss, w);
        r.plane = wb.getCenter()[w];
    }
    const openvdb::Vec3d vs = scene.grid().transform().voxelSize();
    r.cell = std::min({vs[0], vs[1], vs[2]});
    const double eu = wb.max()[u] - wb.min()[u], ev = wb.max()[v] - wb.min()[v];
    r.countU = std::max(1, int(std::ceil(eu / r.cell - 1e-9)));
    r.countV = std::max(1, int(std::ceil(ev / r.cell - 1e-9)));
    r.cornerU = wb.getCenter()[u] - 0.5 * r.countU * r.cell;
    r.cornerV = wb.getCenter()[v] + 0.5 * r.countV * r.cell;
}

/// The raster of the slice @a ss through @a scene; sets the image size and pixel aspect: one
/// pixel per voxel, or the slice fitted into @a width x @a height.
PixelContext::SliceRaster makeSliceRaster(const VolumeScene& scene, const SliceSettings& ss,
                                          int& width, int& height, double& pixelAspect) {
    if (ss.axis < 0 || ss.axis > 2)
        throw ParameterError("axis", "slice axis must be x, y or z");
    if (scene.empty())
        throw Error(scene.grid().getName(), "cannot slice an empty grid");
    const auto& xform = scene.grid().transform();
    const openvdb::CoordBBox box = scene.indexBounds();
    PixelContext::SliceRaster r;
    r.axisW = ss.axis;
    r.axisU = ss.axis == 0 ? 1 : 0;
    r.axisV = ss.axis == 2 ? 1 : 2;
    if (!axisAligned(xform)) {
        worldPlaneRaster(scene, ss, r);
        const double s = std::min(width / double(r.countU), height / double(r.countV));
        if (ss.pixelPerVoxel) {
            width = r.countU;
            height = r.countV;
            pixelAspect = 1.0;
        } else {
            r.scaleU = r.scaleV = s;
            r.offsetX = 0.5 * (width - r.countU * s);
            r.offsetY = 0.5 * (height - r.countV * s);
        }
        return r;
    }
    r.slice = sliceIndex(scene, ss, r.axisW);
    r.loU = box.min()[r.axisU];
    r.loV = box.min()[r.axisV];
    r.countU = box.max()[r.axisU] - r.loU + 1;
    r.countV = box.max()[r.axisV] - r.loV + 1;
    // Flip index axes that run against their world axis, so world up stays up.
    const openvdb::Vec3d o = xform.indexToWorld(openvdb::Vec3d(0.0));
    openvdb::Vec3d eu(0.0), ev(0.0);
    eu[r.axisU] = 1.0;
    ev[r.axisV] = 1.0;
    r.flipU = (xform.indexToWorld(eu) - o)[r.axisU] < 0.0;
    r.flipV = (xform.indexToWorld(ev) - o)[r.axisV] < 0.0;
    const double du = xform.voxelSize()[r.axisU], dv = xform.voxelSize()[r.axisV];
    if (ss.pixelPerVoxel) {
        width = r.countU;
        height = r.countV;
        pixelAspect = du / dv;
    } else {
        const double s = std::min(width / (r.countU * du), height / (r.countV * dv));
        r.scaleU = s * du;
        r.scaleV = s * dv;
        r.offsetX = 0.5 * (width - r.countU * r.scaleU);
        r.offsetY = 0.5 * (height - r.countV * r.scaleV);
    }
    return r;
}

} // namespace

PixelContext::PixelContext(const VolumeScene& scene, const Camera& camera,
                           const RenderSettings& settings)
    : mScene(scene), mCamera(camera), mSettings(settings), mWidth(camera.width()),
      mHeight(camera.height()), mAccessor(scene.grid().getConstAccessor()) {
    if (settings.mode == Mode::Slice) {
        mSlice = makeSliceRaster(scene, settings.slice, mWidth, mHeight, mPixelAspect);
        return;
    }
    if (settings.mode == Mode::XRay || settings.mode == Mode::Mip) {
        mLinear.emplace(scene);
        return;
    }
    if (!isIsoMode(settings.mode) || !isoInRange(scene, settings.iso.iso))
        return;
    if (settings.levelSet) {
        mLevelSet.emplace(scene, settings.iso.iso);
    } else {
        mIso.emplace(scene, settings.iso);
        if (settings.mode != Mode::Iso)
            mGradient.emplace(scene, settings.gradient);
    }
}

namespace {

/// An oblique grid's world plane at a raster position: the trilinear value at its world point.
PixelSample shadeWorldPlane(const VolumeScene& scene, const openvdb::FloatGrid::ConstAccessor& acc,
                            const RenderSettings& settings, const PixelContext::SliceRaster& r,
                            double px, double py) {
    const double fu = (px - r.offsetX) / r.scaleU, fv = (py - r.offsetY) / r.scaleV;
    if (!(fu >= 0.0 && fu < r.countU && fv >= 0.0 && fv < r.countV))
        return background(settings);
    openvdb::Vec3d w;
    w[r.axisU] = r.cornerU + fu * r.cell;
    w[r.axisV] = r.cornerV - fv * r.cell; // raster rows run down, world V up
    w[r.axisW] = r.plane;
    const openvdb::Vec3d p = scene.grid().transform().worldToIndex(w);
    const openvdb::CoordBBox ib = scene.indexBounds();
    for (int a = 0; a < 3; ++a)
        if (!(p[a] >= ib.min()[a] && p[a] <= ib.max()[a])) // interpolated, never extrapolated
            return background(settings);
    const float v = sampleValue(FilterKind::Linear, acc, p);
    PixelSample s;
    s.hit = true;
    s.value = v;
    setGrey(s, greyOf(scene, settings, v));
    s.p = {float(w.x()), float(w.y()), float(w.z())};
    s.z = 0.f;
    return s;
}

/// The slice voxel under a raster position.
PixelSample shadeSlice(const VolumeScene& scene, const openvdb::FloatGrid::ConstAccessor& acc,
                       const RenderSettings& settings, const PixelContext::SliceRaster& r,
                       double px, double py) {
    if (r.world)
        return shadeWorldPlane(scene, acc, settings, r, px, py);
    const double fu = std::floor((px - r.offsetX) / r.scaleU);
    const double fv = std::floor((py - r.offsetY) / r.scaleV);
    if (!(fu >= 0.0 && fu < r.countU && fv >= 0.0 && fv < r.countV))
        return background(settings);
    const int cu = int(fu);
    const int cv = r.countV - 1 - int(fv); // raster rows run down, world V up
    openvdb::Coord ijk;
    ijk[r.axisU] = r.flipU ? r.loU + r.countU - 1 - cu : r.loU + cu;
    ijk[r.axisV] = r.flipV ? r.loV + r.countV - 1 - cv : r.loV + cv;
    ijk[r.axisW] = r.slice;
    const float v = acc.getValue(ijk);
    PixelSample s;
    s.hit = true;
    s.value = v;
    setGrey(s, greyOf(scene, settings, v));
    const openvdb::Vec3d w = scene.grid().transform().indexToWorld(ijk);
    s.p = {float(w.x()), float(w.y()), float(w.z())};
    s.z = 0.f;
    return s;
}

/// X-ray integral or MIP maximum along @a worldRay through the voxel cells of the active box,
/// by the midpoint rule at an index-space step no longer than @a step.
PixelSample shadeMarch(const VolumeScene& scene, LinearSampler& linear,
                       const RenderSettings& settings, const Ray& worldRay, RenderStats* stats) {
    if (scene.empty())
        return background(settings);
    const auto& xform = scene.grid().transform();
    // Mapping eye and eye + dir keeps t a world distance along the index-space ray.
    const openvdb::Vec3d eye = xform.worldToIndex(worldRay.eye());
    const openvdb::Vec3d dir = xform.worldToIndex(worldRay.eye() + worldRay.dir()) - eye;
    const Ray indexRay(eye, dir, 0.0, std::numeric_limits<double>::max());
    const openvdb::CoordBBox ib = scene.indexBounds();
    const openvdb::math::BBox<openvdb::Vec3d> cells(ib.min().asVec3d() - openvdb::Vec3d(0.5),
                                                    ib.max().asVec3d() + openvdb::Vec3d(0.5));
    double t0, t1;
    if (!indexRay.intersects(cells, t0, t1) || !(t1 > t0))
        return background(settings);

    const double indexPerWorld = dir.length();
    const double step = std::max(settings.iso.step, 1e-3);
    const double lengthIndex = (t1 - t0) * indexPerWorld;
    const int n = std::max(1, int(std::ceil(lengthIndex / step - 1e-9)));
    const double dt = (t1 - t0) / n;
    const RaySteps steps{{eye.x(), eye.y(), eye.z()}, {dir.x(), dir.y(), dir.z()}, t0, dt};
    double sum = 0.0;
    float maxV = -std::numeric_limits<float>::max();
    // The samples come in chunks, several at a time with SIMD (LinearSampler::sampleRun()).
    constexpr int kChunk = 256;
    float v[kChunk];
    int taken = 0;
    if (settings.mode == Mode::Mip) {
        // Block by block: a block's range bounds every trilinear sample in it, so a block
        // whose range does not exceed the maximum so far cannot raise it, and its steps are
        // skipped: the maximum is the same as over every step.
        for (int k = 0; k < n;) {
            openvdb::Vec3d frac;
            const openvdb::Coord c = kernels::cellOf(LinearSampler::stepPoint(steps, k), frac);
            if (scene.blockRange(c).max <= maxV) {
                const openvdb::Coord o = kernels::leafOrigin(c);
                if (const int m =
                        runLength(RunBlock{{o.x(), o.y(), o.z()}, nullptr, 0.f}, steps, k, n)) {
                    k += m;
                    continue;
                }
            }
            const int m = linear.sampleBlock(steps, k, std::min(n, k + kChunk), v);
            for (int j = 0; j < m; ++j)
                maxV = std::max(maxV, v[j]);
            k += m;
            taken += m;
        }
    } else {
        // Summed one by one in their order along the ray: the same picture as sample by sample.
        for (int k0 = 0; k0 < n; k0 += kChunk) {
            const int m = std::min(kChunk, n - k0);
            linear.sampleRun(steps, k0, k0 + m, v);
            for (int j = 0; j < m; ++j)
                sum += settings.window ? double(windowGrey(*settings.window, v[j])) : double(v[j]);
        }
        taken = n;
    }
    if (stats)
        stats->samples += std::uint64_t(taken);

    PixelSample s;
    s.hit = true;
    s.z = float(t0);
    const openvdb::Vec3d entry = worldRay(t0);
    s.p = {float(entry.x()), float(entry.y()), float(entry.z())};
    if (settings.mode == Mode::XRay) {
        s.value = float(sum * dt); // dt is a world length
        s.rgba = {s.value, s.value, s.value, 1.f};
    } else {
        s.value = maxV;
        setGrey(s, greyOf(scene, settings, maxV));
    }
    return s;
}

} // namespace

PixelSample shadePixel(PixelContext& ctx, double px, double py, RenderStats* stats) {
    const RenderSettings& settings = ctx.settings();
    if (settings.mode == Mode::Slice) {
        PixelSample s =
            shadeSlice(ctx.scene(), ctx.accessor(), settings, ctx.sliceRaster(), px, py);
        if (stats) {
            ++stats->rays; // one lookup per pixel
            if (s.hit)
                ++stats->hits;
        }
        return s;
    }
    const Ray ray = ctx.camera().ray(px, py);
    if (stats)
        ++stats->rays;
    if (settings.mode == Mode::XRay || settings.mode == Mode::Mip) {
        PixelSample s = shadeMarch(ctx.scene(), *ctx.linearSampler(), settings, ray, stats);
        if (stats && s.hit)
            ++stats->hits; // the ray crossed the box
        return s;
    }

    std::optional<IsoHit> hit;
    std::optional<openvdb::Vec3d> normal;
    if (LevelSetPath* levelSet = ctx.levelSetPath()) {
        openvdb::Vec3d n;
        hit = levelSet->intersect(ray, &n);
        if (hit && n.lengthSqr() > 0.0)
            normal = n;
    } else if (IsoIntersector* iso = ctx.isoIntersector()) {
        int samples = 0;
        std::optional<Ray::TimeSpan> reach;
        if (const TileSpans* spans = ctx.tileSpans())
            reach = spans->span(px, py);
        // No block that can reach the iso-value lies in the pixel's tile: the ray misses.
        if (!ctx.tileSpans() || reach)
            hit = iso->intersect(ray, &samples, reach ? &*reach : nullptr);
        if (stats) {
            stats->samples += std::uint64_t(std::max(samples, 0));
            if (hit)
                stats->hitSamples += std::uint64_t(std::max(samples, 0));
            if (ctx.tileSpans() && !reach)
                ++stats->skippedRays;
        }
        if (GradientSampler* gradient = ctx.gradientSampler(); hit && gradient) {
            const openvdb::Coord cell = openvdb::Coord::floor(hit->index);
            normal =
                gradient->normal(hit->index, iso->cachedCubicBlock(gradient->blockFilter(), cell));
        }
    }
    if (!hit)
        return background(settings);

    PixelSample s;
    s.hit = true;
    s.z = float(hit->t);
    s.p = {float(hit->world.x()), float(hit->world.y()), float(hit->world.z())};
    s.value = settings.iso.iso;
    const openvdb::Vec3d toEye = -ray.dir();
    if (stats) {
        ++stats->hits;
        if (hit->enteredInside)
            ++stats->enteredInside;
    }
    if (settings.mode != Mode::Iso && !normal) {
        normal = toEye; // a flat spot of the field: face the viewer rather than go black
        if (stats)
            ++stats->zeroGradients;
    }
    if (normal)
        s.n = {float(normal->x()), float(normal->y()), float(normal->z())};
    Color3 c;
    switch (settings.mode) {
    case Mode::Normals:
        c = shadeNormal(*normal);
        break;
    case Mode::Phong:
        c = shadePhong(settings.phong, *normal, toEye);
        break;
    default:
        c = shadeIso();
        break;
    }
    s.rgba = {c.x(), c.y(), c.z(), 1.f};
    return s;
}

void finishImage(Film& film, Mode mode) {
    if (mode != Mode::XRay)
        return;
    float peak = 0.f;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            peak = std::max(peak, film.value(x, y));
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            if (!film.hit(x, y))
                continue;
            const float g = srgbToLinear(peak > 0.f ? film.value(x, y) / peak : 0.f);
            float* px = film.rgba(x, y);
            px[0] = px[1] = px[2] = g;
        }
    }
}

Film renderImage(const VolumeScene& scene, const Camera& camera, const RenderSettings& settings,
                 RenderStats* stats, const ProgressFn& progress) {
    // The first context checks the settings on this thread (errors surface here, not in a
    // worker), gives the image size, and is copied once per worker thread: copies share what
    // is expensive to build (the level set) and own their accessors.
    const auto setupStart = std::chrono::steady_clock::now();
    const PixelContext probe(scene, camera, settings);
    const int width = probe.width(), height = probe.height();
    Film film(width, height, settings.aovs);
    film.setPixelAspect(probe.pixelAspect());

    tbb::enumerable_thread_specific<std::optional<PixelContext>> contexts;
    tbb::enumerable_thread_specific<RenderStats> localStats;
    const int tile = std::max(1, settings.tileSize);
    const std::size_t total = film.pixelCount();
    std::atomic<std::size_t> done{0};
    std::mutex progressMutex;
    // Tile bounds for the iso march: drawn from the block tables built so far, which a first
    // pass over one pixel in kTile^2 builds where rays go (on a first frame none are built).
    const bool bounded = settings.tileSpans && probe.tracesIso() && usesReach(settings.iso);
    constexpr int T = TileSpans::kTile;
    std::optional<TileSpans> spans;

    // Shades the pixels of @a r (those of the first pass only once), then reports progress.
    auto shadeBlock = [&](const tbb::blocked_range2d<int>& r, bool firstPass) {
        std::optional<PixelContext>& ctx = contexts.local();
        if (!ctx)
            ctx.emplace(probe);
        ctx->setTileSpans(spans ? &*spans : nullptr);
        RenderStats& st = localStats.local();
        std::size_t n = 0;
        for (int y = r.rows().begin(); y != r.rows().end(); ++y) {
            const bool firstRow = bounded && y % T == 0;
            for (int x = r.cols().begin(); x != r.cols().end(); ++x) {
                if (firstRow && x % T == 0 ? !firstPass : firstPass)
                    continue;
                film.set(x, y, shadePixel(*ctx, x + 0.5, y + 0.5, &st));
                ++n;
            }
        }
        const std::size_t now = done.fetch_add(n) + n;
        if (progress) {
            std::unique_lock<std::mutex> lock(progressMutex, std::try_to_lock);
            if (lock)
                progress(double(now) / double(std::max<std::size_t>(total, 1)));
        }
    };

    const auto start = std::chrono::steady_clock::now();
    if (bounded) {
        tbb::parallel_for(tbb::blocked_range2d<int>(0, height, tile * T, 0, width, tile * T),
                          [&](const tbb::blocked_range2d<int>& r) { shadeBlock(r, true); });
        spans.emplace(scene, camera, settings.iso.iso);
    }
    tbb::parallel_for(tbb::blocked_range2d<int>(0, height, tile, 0, width, tile),
                      [&](const tbb::blocked_range2d<int>& r) { shadeBlock(r, false); });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    finishImage(film, settings.mode);
    if (progress)
        progress(1.0);
    if (stats) {
        RenderStats sum;
        for (const RenderStats& s : localStats)
            sum.add(s);
        for (std::optional<PixelContext>& ctx : contexts) {
            if (ctx && ctx->isoIntersector())
                sum.march.add(ctx->isoIntersector()->counts());
        }
        sum.traceSeconds = seconds;
        sum.setupSeconds = std::chrono::duration<double>(start - setupStart).count();
        stats->add(sum);
    }
    return film;
}

void checkSweep(const Sweep& sweep, Mode mode) {
    if (sweep.frames < 1)
        throw ParameterError("frames", "an animation needs at least one frame");
    if (!std::isfinite(sweep.from) || !std::isfinite(sweep.to))
        throw ParameterError("sweep", "sweep bounds must be finite");
    if (sweep.parameter == Sweep::Parameter::Iso && !isIsoMode(mode))
        throw ParameterError("sweep", "an iso sweep needs an iso mode (iso, normals or phong)");
    if (mode == Mode::Slice)
        throw ParameterError("sweep", "slices do not use the camera: nothing to sweep");
}

void routeLevelSet(RenderSettings& settings, const VolumeScene& scene, bool isoGiven) {
    if (scene.grid().getGridClass() != openvdb::GRID_LEVEL_SET || !isIsoMode(settings.mode))
        return;
    settings.levelSet = true;
    if (!isoGiven)
        settings.iso.iso = 0.f;
}

void renderAnimation(const VolumeScene& scene, const CameraSettings& cameraSettings,
                     const RenderSettings& settings, const Sweep& sweep, const FrameSink& sink,
                     RenderStats* stats, const ProgressFn& progress) {
    // The whole animation is the part that holds every frame: one mechanism for both.
    checkSweep(sweep, settings.mode);
    renderFrames(scene, cameraSettings, settings, sweep, allFrames(sweep), sink, stats, progress);
}

} // namespace scanvdb::render
