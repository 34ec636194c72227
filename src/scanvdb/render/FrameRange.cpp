#include <scanvdb/render/FrameRange.h>

#include <scanvdb/core/Error.h>

#include <string>

namespace scanvdb::render {

FrameRange allFrames(const Sweep& sweep) {
    return {0, sweep.frames - 1};
}

void checkFrameRange(const FrameRange& range, const Sweep& sweep) {
    if (range.first < 0 || range.first > range.last || range.last >= sweep.frames)
        throw ParameterError("frameRange", "frames " + std::to_string(range.first) + "-" +
                                               std::to_string(range.last) +
                                               " are not a range of the animation's frames 0-" +
                                               std::to_string(sweep.frames - 1));
}

void sweepFrame(const Sweep& sweep, int frame, CameraSettings& camera, RenderSettings& settings) {
    const double a = sweep.frames > 1 ? double(frame) / double(sweep.frames - 1) : 0.0;
    const double value = sweep.from + a * (sweep.to - sweep.from);
    if (sweep.parameter == Sweep::Parameter::Azimuth)
        camera.azimuthDeg = value;
    else
        settings.iso.iso = float(value);
}

void renderFrames(const VolumeScene& scene, const CameraSettings& cameraSettings,
                  const RenderSettings& settings, const Sweep& sweep, const FrameRange& range,
                  const FrameSink& sink, RenderStats* stats, const ProgressFn& progress) {
    checkSweep(sweep, settings.mode);
    checkFrameRange(range, sweep);
    const int n = range.count();
    for (int f = range.first; f <= range.last; ++f) {
        CameraSettings cs = cameraSettings;
        RenderSettings rs = settings;
        sweepFrame(sweep, f, cs, rs);
        const Camera camera(cs, scene.framingBounds());
        ProgressFn frameProgress;
        if (progress) {
            frameProgress = [&progress, i = f - range.first, n](double x) {
                progress((i + x) / n);
            };
        }
        sink(f, renderImage(scene, camera, rs, stats, frameProgress));
    }
}

} // namespace scanvdb::render
