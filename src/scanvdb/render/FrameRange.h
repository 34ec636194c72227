#pragma once

/// @file FrameRange.h
/// @brief A part of an animation: frames first..last of a Sweep, so that several processes
/// (or machines) can each render some frames and the parts concatenate.
///
/// Frames are numbered from 0, as the numbered files of an animation are (frame_000.png is
/// frame 0). Frame f of a part is the frame f of the whole animation, bit for bit: its camera
/// and iso-value depend only on f and the sweep, never on the part.

#include <scanvdb/render/Renderer.h>

namespace scanvdb::render {

/// Frames first..last (both included, from 0) of an animation.
struct FrameRange {
    int first = 0;
    int last = 0;
    int count() const { return last - first + 1; }
};

/// All frames of @a sweep.
FrameRange allFrames(const Sweep& sweep);

/// Throws ParameterError("frameRange", ...) unless 0 <= first <= last < sweep.frames.
void checkFrameRange(const FrameRange& range, const Sweep& sweep);

/// The camera and render settings of frame @a frame of @a sweep: the swept azimuth or
/// iso-value, linear from sweep.from (frame 0) to sweep.to (the last frame).
void sweepFrame(const Sweep& sweep, int frame, CameraSettings& camera, RenderSettings& settings);

/// renderAnimation() for the frames of @a range only: hands each to @a sink (with its frame
/// number in the whole animation) before the next is made. @a progress runs over the range.
void renderFrames(const VolumeScene& scene, const CameraSettings& cameraSettings,
                  const RenderSettings& settings, const Sweep& sweep, const FrameRange& range,
                  const FrameSink& sink, RenderStats* stats = nullptr,
                  const ProgressFn& progress = {});

} // namespace scanvdb::render
