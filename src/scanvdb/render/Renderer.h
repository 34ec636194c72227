#pragma once

/// @file Renderer.h
/// @brief The pictures of `scanvdb render`: slices, x-ray, MIP, and iso-surfaces shown white,
/// as normals or Phong shaded (the views of docs/ORIGINS.md, done on a sparse grid).
///
/// Two layers, so that another back end (NanoVDB on a GPU) can replace either:
/// - shadePixel(): a pure function of a per-thread PixelContext and a raster position;
/// - renderImage(): the TBB loop over image tiles that calls it and fills a Film.
/// The picture does not depend on the thread count: every pixel is computed on its own, and
/// the only image-wide quantity (the x-ray normalisation) is taken after the loop.
/// The library never sets a thread count; the caller (the CLI) may, with tbb::global_control.
///
/// Display values: the iso modes store linear colour; the data modes (slice, xray, mip) store
/// srgbToLinear(grey) with grey the value mapped linearly to [0, 1] (see Film.h), while the
/// Film's value plane keeps the raw number (voxel value, integral, maximum).

#include <scanvdb/core/NameTable.h>
#include <scanvdb/render/Camera.h>
#include <scanvdb/render/Film.h>
#include <scanvdb/render/Gradient.h>
#include <scanvdb/render/IsoIntersector.h>
#include <scanvdb/render/LevelSetPath.h>
#include <scanvdb/render/LinearSampler.h>
#include <scanvdb/render/Shading.h>
#include <scanvdb/render/TileSpans.h>
#include <scanvdb/render/VolumeScene.h>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::render {

enum class Mode { Slice, XRay, Mip, Iso, Normals, Phong };

inline constexpr core::NameTable<Mode, 6> kModeNames{"mode",
                                                     "mode",
                                                     {{{Mode::Slice, "slice"},
                                                       {Mode::XRay, "xray"},
                                                       {Mode::Mip, "mip"},
                                                       {Mode::Iso, "iso"},
                                                       {Mode::Normals, "normals"},
                                                       {Mode::Phong, "phong"}}}};
/// True for the modes that trace an iso-surface (iso, normals, phong).
bool isIsoMode(Mode mode);

/// One axis-aligned slice through the grid: a plane of constant world x, y or z.
/// Orientation (each the view of the matching camera, with the image axes along world axes):
/// - z: world +x right, world +y up (seen from +z);
/// - y: world +x right, world +z up (seen from -y, the default camera's front view);
/// - x: world +y right, world +z up (seen from +x, azimuth 90).
/// On a grid whose index axes run along the world axes (a diagonal index-to-world map, mirrored
/// axes included) the slice is an index slice, its pixels the voxels (index axes whose world
/// direction is negative are flipped so that the orientation above stays true). On an oblique
/// grid (rotated, sheared or with permuted axes: a scan acquired at an angle) it is still the
/// world plane, sampled trilinearly at each pixel centre on a world-aligned raster of square
/// cells as large as the smallest voxel edge, over the world box of the active voxels' cells;
/// pixels whose point lies outside the box of the active voxel centres (where the value would
/// be extrapolated) are background. There, `index` N of the
/// index range lo..hi along the axis names the plane through the middle of the N-th of the
/// hi - lo + 1 equal layers of that world box, and `at` the plane at exactly that coordinate.
struct SliceSettings {
    int axis = 2; ///< 0 = x, 1 = y, 2 = z
    /// Index-space slice; unset: from @a at, else the middle of the active box.
    std::optional<int> index;
    /// World coordinate along the axis, rounded to the nearest voxel slice.
    std::optional<double> at;
    /// True: one pixel per voxel (the film's size is the slice's, the camera's size is
    /// ignored) and Film::pixelAspect() records the voxel shape. False: the slice is fitted
    /// into the camera's image with square pixels and nearest-voxel lookup.
    bool pixelPerVoxel = true;
};

struct RenderSettings {
    Mode mode = Mode::Phong;
    /// The iso-surface search; its step (index-space voxels) is also the x-ray / MIP step.
    IsoSettings iso;
    GradientSettings gradient;
    PhongParams phong;
    SliceSettings slice;
    /// Trace with the level-set comparison path (LevelSetPath) instead of IsoIntersector.
    bool levelSet = false;
    /// Values shown black to white by slice, X-ray and MIP ([lower, upper], Window.h); unset:
    /// the grid's value range. X-ray integrates the windowed grey instead of the raw value.
    std::optional<std::array<float, 2>> window;
    /// Colour and alpha of pixels whose ray misses.
    std::array<float, 4> background{0.f, 0.f, 0.f, 1.f};
    /// Edge of the square image tiles given to one task.
    int tileSize = 16;
    /// Keep the depth, point and normal planes in the film (Film::hasAovs()); a picture that
    /// is only shown or written as colour leaves them out. The colour is the same either way.
    bool aovs = true;
    /// Bound each iso ray by its image tile's TileSpans (render/TileSpans.h) where the march
    /// can use them (usesReach()). The picture is the same either way; off, every ray walks
    /// from its box entry (tests/render/TileSpansTest.cpp compares the two).
    bool tileSpans = true;
};

/// Counters of one render. Sums of integers, so they are the same for any thread count.
struct RenderStats {
    std::uint64_t rays = 0;
    std::uint64_t hits = 0;
    /// Hits whose ray started inside the iso-surface (the eye or the box entry was inside).
    std::uint64_t enteredInside = 0;
    /// Field samples taken (march, refinement, x-ray and MIP samples).
    std::uint64_t samples = 0;
    /// Hits whose gradient vanished; their normal falls back to facing the viewer.
    std::uint64_t zeroGradients = 0;
    /// Of the samples, those of rays that hit (the rest were taken by rays that missed).
    std::uint64_t hitSamples = 0;
    /// Iso rays whose image tile no block reaching the iso-value covers (TileSpans): they
    /// missed without a march.
    std::uint64_t skippedRays = 0;
    /// What the iso march did (IsoIntersector::counts()), summed over the threads.
    MarchCounts march;
    /// Wall time of the tracing loop alone (no I/O, no scene set-up).
    double traceSeconds = 0.0;
    /// Wall time of renderImage() before the loop: the per-thread contexts and what the
    /// scene builds whole on first use (a gradient grid, a level set). The B-spline
    /// coefficients are built inside the loop, per super-block as the rays reach them.
    double setupSeconds = 0.0;

    void add(const RenderStats& other);
    /// Rays per second of the tracing loop, in millions (0 before any ray).
    double mraysPerSecond() const {
        return traceSeconds > 0.0 ? double(rays) / traceSeconds * 1e-6 : 0.0;
    }
    double samplesPerRay() const { return rays > 0 ? double(samples) / double(rays) : 0.0; }
};

/// Called with the finished fraction in [0, 1].
/// @warning Called from worker threads, one call at a time; keep it short.
using ProgressFn = std::function<void(double)>;

/// Per-thread state of shadePixel(): the intersector and gradient sampler (each holds value
/// accessors, which are caches, not shared state) and the slice raster. shadePixel() takes it
/// by non-const reference because tracing fills those caches; the picture depends only on the
/// scene, the camera and the settings.
/// Copying is cheap (copies share the scene and the level set, and own fresh caches): build
/// one, then copy it into each worker thread.
/// @warning One per thread; reuse it for many pixels.
class PixelContext {
public:
    /// Builds what @a settings.mode needs. Throws scanvdb::Error for settings the scene
    /// cannot honour (a slice index outside the grid, an axis other than 0..2).
    PixelContext(const VolumeScene& scene, const Camera& camera, const RenderSettings& settings);

    const VolumeScene& scene() const { return mScene; }
    const Camera& camera() const { return mCamera; }
    const RenderSettings& settings() const { return mSettings; }
    /// Size of the image this context renders (the camera's, or the slice raster's).
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    double pixelAspect() const { return mPixelAspect; }

    /// The slice's raster: image x runs along index axis axisU, image up along axisV, over
    /// the active box [loU, loU + countU) x [loV, loV + countV) of slice @a slice on axisW.
    struct SliceRaster {
        int axisU = 0, axisV = 1, axisW = 2;
        int slice = 0;
        int loU = 0, loV = 0, countU = 1, countV = 1;
        bool flipU = false, flipV = false;
        /// Pixels per voxel and the raster offset of the slice's corner (1 and 0 for one pixel
        /// per voxel).
        double scaleU = 1.0, scaleV = 1.0, offsetX = 0.0, offsetY = 0.0;
        /// An oblique grid's world plane (SliceSettings): axes are world axes, the plane is
        /// world axisW = plane, raster cells have edge @a cell and the raster's top-left corner
        /// lies at world (cornerU, cornerV); countU x countV cells.
        bool world = false;
        double plane = 0.0, cell = 1.0, cornerU = 0.0, cornerV = 0.0;
    };
    const SliceRaster& sliceRaster() const { return mSlice; }

    /// The tracer the settings call for, or nullptr: the level-set path, or the iso-surface
    /// intersector with (in the shaded modes) its gradient sampler.
    LevelSetPath* levelSetPath() { return mLevelSet ? &*mLevelSet : nullptr; }
    IsoIntersector* isoIntersector() { return mIso ? &*mIso : nullptr; }
    /// True when this context traces with the iso-surface intersector (isoIntersector()).
    bool tracesIso() const { return mIso.has_value(); }
    GradientSampler* gradientSampler() { return mGradient ? &*mGradient : nullptr; }
    /// The x-ray and MIP modes' samples (nullptr in the other modes).
    LinearSampler* linearSampler() { return mLinear ? &*mLinear : nullptr; }
    /// Voxel lookups of the slice modes.
    const openvdb::FloatGrid::ConstAccessor& accessor() const { return mAccessor; }
    /// The frame's tile bounds for the iso march (nullptr: none, every ray walks its box).
    const TileSpans* tileSpans() const { return mTileSpans; }
    void setTileSpans(const TileSpans* spans) { mTileSpans = spans; }

private:
    const VolumeScene& mScene;
    const Camera& mCamera;
    const RenderSettings& mSettings;
    int mWidth, mHeight;
    double mPixelAspect = 1.0;
    SliceRaster mSlice;
    std::optional<IsoIntersector> mIso;
    std::optional<GradientSampler> mGradient;
    std::optional<LevelSetPath> mLevelSet;
    std::optional<LinearSampler> mLinear;
    openvdb::FloatGrid::ConstAccessor mAccessor;
    const TileSpans* mTileSpans = nullptr;
};

/// The sample of raster position (@a px, @a py) (pixel centres at +0.5): colour, AOVs and the
/// raw value. Never throws; a ray that misses returns the background with hit = false. X-ray
/// pixels come back with their raw integral as grey (finishImage() normalises the image).
/// @param stats counters to add to (may be null)
PixelSample shadePixel(PixelContext& ctx, double px, double py, RenderStats* stats = nullptr);

/// What a mode does once every pixel exists: x-ray divides by the brightest pixel's integral
/// (a whole-image quantity, so the picture does not depend on the tiling); the other modes
/// are final as shaded.
void finishImage(Film& film, Mode mode);

/// Renders the whole image over tiles in parallel. Throws scanvdb::Error for impossible
/// settings (see PixelContext). An iso-value outside the scene's value range renders an
/// empty picture (every pixel the background).
Film renderImage(const VolumeScene& scene, const Camera& camera, const RenderSettings& settings,
                 RenderStats* stats = nullptr, const ProgressFn& progress = {});

/// What an animation varies, linearly from @a from (first frame) to @a to (last frame).
struct Sweep {
    enum class Parameter { Iso, Azimuth };
    Parameter parameter = Parameter::Azimuth;
    double from = 0.0, to = 360.0;
    int frames = 1;
};
inline constexpr core::NameTable<Sweep::Parameter, 2> kSweepParameterNames{
    "sweep",
    "sweep parameter",
    {{{Sweep::Parameter::Iso, "iso"}, {Sweep::Parameter::Azimuth, "azimuth"}}}};

/// Throws ParameterError unless @a sweep can animate @a mode: at least one frame, finite
/// bounds, an iso sweep only in an iso mode, and no sweep of a slice (it has no camera).
void checkSweep(const Sweep& sweep, Mode mode);

/// A level-set grid (class GRID_LEVEL_SET: `convert --levelset`'s surface, Houdini's SDFs) is
/// traced by the level-set path in the iso modes, at its zero crossing unless @a isoGiven.
/// Other grids leave @a settings as they are.
void routeLevelSet(RenderSettings& settings, const VolumeScene& scene, bool isoGiven);

/// Receives each frame of an animation as soon as it is rendered (frame number from 0).
using FrameSink = std::function<void(int frame, const Film& film)>;

/// Renders @a sweep.frames pictures, each with its own camera (built from @a cameraSettings
/// with the swept azimuth) or iso-value, handing each to @a sink before the next is made: the
/// memory of an animation is one frame. @a stats sums all frames.
void renderAnimation(const VolumeScene& scene, const CameraSettings& cameraSettings,
                     const RenderSettings& settings, const Sweep& sweep, const FrameSink& sink,
                     RenderStats* stats = nullptr, const ProgressFn& progress = {});

} // namespace scanvdb::render
