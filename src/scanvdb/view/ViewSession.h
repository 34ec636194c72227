#pragma once

/// @file ViewSession.h
/// @brief The viewer's renderer: one volume, its VolumeScene built once, frame requests turned
/// into encoded images, newest first.
///
/// Latest wins: a request that carries a client and a sequence number is dropped (FrameDropped)
/// as soon as a newer one from the same client has arrived, whether it is still waiting for a
/// render slot or already rendering (the render stops at its next tile). At most a fixed number
/// of frames render at once; a request that finds no slot within a bounded wait is refused
/// (FrameBusy), so a burst of requests can neither pile up work nor starve the newest.

#include <scanvdb/view/FrameRequest.h>
#include <scanvdb/volume/ValueRange.h>

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace scanvdb::view {

/// The request was outdated by a newer one from the same client.
class FrameDropped : public std::runtime_error {
public:
    FrameDropped() : std::runtime_error("frame dropped: a newer request arrived") {}
};

/// No render slot became free in time.
class FrameBusy : public std::runtime_error {
public:
    FrameBusy() : std::runtime_error("busy: every render slot is taken") {}
};

struct FrameResult {
    std::vector<unsigned char> bytes;
    std::string mimeType;
    int width = 0, height = 0;
    render::RenderStats stats;
    double renderMs = 0.0, encodeMs = 0.0;
};

/// @warning Thread safe: renderFrame() and info() may be called from any number of threads.
class ViewSession {
public:
    /// Builds the scene, the scene of its coarse copy (kPreviewLevel, from a copy of the grid)
    /// and the filter data the default settings use, so that the first frame does not pay for
    /// them. Throws scanvdb::Error for a grid the renderer cannot take.
    /// @param maxConcurrent frames rendered at once (>= 1)
    /// @param defaultWindow the window of requests that give none (a preset or LEVEL,WIDTH;
    ///        empty: none); throws ParameterError("window", ...) for another text
    /// @param valueRange the grid's range from a trusted record (render::SceneOptions)
    explicit ViewSession(openvdb::FloatGrid::ConstPtr grid, int maxConcurrent = 2,
                         std::string defaultWindow = {},
                         std::optional<volume::ValueRange> valueRange = std::nullopt);
    ~ViewSession();

    const render::VolumeScene& scene() const { return *mScene; }
    /// The scene of the coarse copy frames with lod = kPreviewLevel render.
    const render::VolumeScene& previewScene() const { return *mPreview; }
    const std::string& defaultWindow() const { return mDefaultWindow; }

    /// One JSON object describing the volume for the page: grid name and class, value range,
    /// index and world boxes, the default iso-value and window, and the largest frame edge.
    std::string info() const;

    /// Renders and encodes one frame. Throws FrameDropped, FrameBusy, or scanvdb::Error /
    /// ParameterError for settings the renderer refuses.
    FrameResult renderFrame(const FrameRequest& request);

private:
    /// Records @a request as its client's newest; false when a newer one is known.
    bool markLatest(const FrameRequest& request);
    bool superseded(const FrameRequest& request);
    /// A newer request of the request's client is known (mMutex held).
    bool newerKnownLocked(const FrameRequest& request) const;
    class Slot;

    std::unique_ptr<render::VolumeScene> mScene, mPreview;
    const int mMaxConcurrent;
    const std::string mDefaultWindow;
    std::mutex mMutex;
    std::condition_variable mFree;
    int mActive = 0;
    std::map<std::string, std::uint64_t> mLatest;
};

} // namespace scanvdb::view
