#pragma once

/// @file FrameRequest.h
/// @brief What the viewer's page may ask for: one frame of the one volume, as a validated
/// set of view parameters, and the camera and render settings it stands for.
///
/// The page sends plain key=value pairs (an HTTP query). Nothing in them names a file: they
/// choose a mode, an iso-value, a camera and an image size, all checked against the scene
/// before anything is rendered. Every check throws scanvdb::ParameterError naming the request
/// field, so the server can answer with that one line.

#include <scanvdb/render/Renderer.h>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace scanvdb::view {

/// The largest frame edge a request may ask for.
constexpr int kMaxFrameEdge = 4096;
/// The coarse level (volume::coarseLevel) the viewer keeps for the frames it shows while the
/// view moves: an eighth of the voxels, so a frame is cheaper where the march is the cost.
constexpr int kPreviewLevel = 1;

/// One validated frame request. Angles in degrees; pan in units of the scene's bounding
/// radius, along the camera's right and up axes.
struct FrameRequest {
    render::Mode mode = render::Mode::Phong;
    double iso = 0.5;
    int width = 512, height = 512;
    render::Projection projection = render::Projection::Orthographic;
    double azimuth = 0.0, elevation = 0.0, zoom = 1.0, fov = 40.0;
    double panX = 0.0, panY = 0.0;
    int axis = 2;
    /// Slice index (index space) along @a axis; unset: the middle of the active box.
    std::optional<int> slice;
    render::FilterKind filter = render::FilterKind::BSpline;
    render::GradientKind gradient = render::GradientKind::Auto;
    /// Values shown black to white by slice, xray and mip (RenderSettings::window); unset:
    /// the volume's value range. The iso modes ignore it.
    std::optional<std::array<float, 2>> window;
    /// The window as spelled (a preset or LEVEL,WIDTH), for the command line; empty: none.
    std::string windowText;
    /// 0: the volume; kPreviewLevel: its coarse copy (the iso modes, x-ray and MIP; slices
    /// always show the volume's voxels). The camera is the volume's either way.
    int lod = 0;
    enum class Format { Png, Jpeg };
    Format format = Format::Png;
    /// Latest wins: a request with a sequence number is dropped once a newer one from the
    /// same client has arrived. Without one (a saved frame, a script) it always renders.
    std::string client;
    std::optional<std::uint64_t> seq;
};

/// The iso-value of a request that gives none: `scanvdb render`'s default (0.5, or 0 for a
/// level set) clamped into the scene's value range.
double defaultIso(const render::VolumeScene& scene);

/// Parses and checks @a fields against @a scene: unknown or repeated fields, numbers that
/// are not finite, iso-values outside the scene's value range, sizes above kMaxFrameEdge,
/// unknown modes, filters or operators, slice indices outside the active box, windows that
/// are neither a preset nor LEVEL,WIDTH. Throws scanvdb::ParameterError naming the field.
/// A request without a `window` field gets @a defaultWindow (a preset or LEVEL,WIDTH; empty:
/// none); `window=` (empty) asks for none.
FrameRequest parseFrameRequest(const std::multimap<std::string, std::string>& fields,
                               const render::VolumeScene& scene,
                               const std::string& defaultWindow = {});

/// What renderImage() needs for a request: the camera settings (with an explicit eye, look-at
/// point and frame where the view is panned, so that `scanvdb render` can be given the same
/// numbers) and the render settings (the `scanvdb render` defaults for everything the page
/// does not choose).
struct FrameSetup {
    render::CameraSettings camera;
    render::RenderSettings settings;
};

FrameSetup frameSetup(const FrameRequest& request, const render::VolumeScene& scene);

} // namespace scanvdb::view
