#include <scanvdb/view/ViewSession.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/output/ImageWriter.h>
#include <scanvdb/render/Window.h>
#include <scanvdb/volume/CoarseLevel.h>

#include <nlohmann/json.hpp>

#include <chrono>

namespace scanvdb::view {

namespace {

/// Clients remembered for latest-wins; the oldest names are forgotten beyond this.
constexpr std::size_t kMaxClients = 64;
/// How long a request waits for a render slot before it is refused.
constexpr auto kSlotWait = std::chrono::seconds(20);

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

nlohmann::json box(const openvdb::CoordBBox& b) {
    return {{b.min().x(), b.min().y(), b.min().z()}, {b.max().x(), b.max().y(), b.max().z()}};
}

} // namespace

/// A render slot held for the lifetime of one frame.
class ViewSession::Slot {
public:
    Slot(ViewSession& s, const FrameRequest& r) : mSession(s) {
        std::unique_lock<std::mutex> lock(s.mMutex);
        const bool got = s.mFree.wait_for(
            lock, kSlotWait, [&] { return s.mActive < s.mMaxConcurrent || s.newerKnownLocked(r); });
        if (s.newerKnownLocked(r))
            throw FrameDropped();
        if (!got)
            throw FrameBusy();
        ++s.mActive;
    }
    ~Slot() {
        {
            std::lock_guard<std::mutex> lock(mSession.mMutex);
            --mSession.mActive;
        }
        mSession.mFree.notify_all();
    }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;

private:
    ViewSession& mSession;
};

ViewSession::ViewSession(openvdb::FloatGrid::ConstPtr grid, int maxConcurrent,
                         std::string defaultWindow, std::optional<volume::ValueRange> valueRange)
    : mScene(std::make_unique<render::VolumeScene>(grid, render::SceneOptions{{}, {}, valueRange})),
      mMaxConcurrent(std::max(1, maxConcurrent)), mDefaultWindow(std::move(defaultWindow)) {
    if (!mDefaultWindow.empty())
        render::parseWindow(mDefaultWindow);
    render::SceneOptions preview;
    preview.framing = mScene->worldBounds();
    mPreview = std::make_unique<render::VolumeScene>(
        volume::coarseLevel(mScene->grid().deepCopy(), kPreviewLevel), preview);
}

ViewSession::~ViewSession() = default;

std::string ViewSession::info() const {
    const render::VolumeScene& s = *mScene;
    const openvdb::BBoxd w = s.worldBounds();
    nlohmann::json j;
    j["grid"] = s.grid().getName();
    j["levelSet"] = s.grid().getGridClass() == openvdb::GRID_LEVEL_SET;
    j["min"] = s.minValue();
    j["max"] = s.maxValue();
    j["iso"] = defaultIso(s);
    j["window"] = mDefaultWindow;
    j["empty"] = s.empty();
    j["indexBox"] = box(s.indexBounds());
    j["worldBox"] = {{w.min().x(), w.min().y(), w.min().z()},
                     {w.max().x(), w.max().y(), w.max().z()}};
    j["maxEdge"] = kMaxFrameEdge;
    j["previewLevel"] = kPreviewLevel;
    return j.dump();
}

bool ViewSession::markLatest(const FrameRequest& r) {
    std::uint64_t newest;
    {
        std::lock_guard<std::mutex> lock(mMutex);
        auto it = mLatest.find(r.client);
        if (it == mLatest.end()) {
            if (mLatest.size() >= kMaxClients)
                mLatest.erase(mLatest.begin());
            it = mLatest.emplace(r.client, *r.seq).first;
        }
        it->second = std::max(it->second, *r.seq);
        newest = it->second;
    }
    // Waiters of this client re-check whether they are outdated now.
    mFree.notify_all();
    return newest == *r.seq;
}

bool ViewSession::newerKnownLocked(const FrameRequest& r) const {
    if (!r.seq)
        return false;
    const auto it = mLatest.find(r.client);
    return it != mLatest.end() && it->second > *r.seq;
}

bool ViewSession::superseded(const FrameRequest& r) {
    std::lock_guard<std::mutex> lock(mMutex);
    return newerKnownLocked(r);
}

FrameResult ViewSession::renderFrame(const FrameRequest& request) {
    if (request.seq && !markLatest(request))
        throw FrameDropped();
    const FrameSetup setup = frameSetup(request, *mScene);
    const render::Camera camera(setup.camera, mScene->worldBounds());

    FrameResult out;
    render::Film film;
    {
        Slot slot(*this, request);
        const auto start = std::chrono::steady_clock::now();
        // Throwing from the progress callback cancels the TBB loop; the exception reaches here.
        render::ProgressFn progress;
        if (request.seq) {
            progress = [this, &request](double) {
                if (superseded(request))
                    throw FrameDropped();
            };
        }
        // The camera is the volume's, so the coarse frames of a moving view line up with the
        // full ones that follow.
        const bool coarse = request.lod > 0 && request.mode != render::Mode::Slice;
        film = render::renderImage(coarse ? *mPreview : *mScene, camera, setup.settings, &out.stats,
                                   progress);
        out.renderMs = msSince(start);
    }
    const auto start = std::chrono::steady_clock::now();
    const bool png = request.format == FrameRequest::Format::Png;
    out.bytes =
        output::encodeImage(film, png ? output::MemoryFormat::Png : output::MemoryFormat::Jpeg);
    out.encodeMs = msSince(start);
    out.mimeType = png ? "image/png" : "image/jpeg";
    out.width = film.width();
    out.height = film.height();
    return out;
}

} // namespace scanvdb::view
