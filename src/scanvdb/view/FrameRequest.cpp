#include <scanvdb/view/FrameRequest.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/render/Window.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

namespace scanvdb::view {

namespace {

/// Every field a request may carry (token is the server's, checked before parsing).
const std::set<std::string> kFields{"mode",  "iso",    "w",        "h",      "proj",   "az",
                                    "el",    "zoom",   "fov",      "panx",   "pany",   "axis",
                                    "slice", "filter", "gradient", "format", "client", "seq",
                                    "token", "window", "lod"};

/// A bound as a person writes it (0.01, not 0.010000).
std::string shown(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
}

double number(const std::string& field, const std::string& text, double lo, double hi) {
    double v = 0.0;
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (text.empty() || r.ec != std::errc() || r.ptr != end)
        throw ParameterError(field, "'" + text + "' is not a number");
    if (!std::isfinite(v))
        throw ParameterError(field, "must be finite, got '" + text + "'");
    if (v < lo || v > hi)
        throw ParameterError(field,
                             "'" + text + "' is outside [" + shown(lo) + ", " + shown(hi) + "]");
    return v;
}

long long integer(const std::string& field, const std::string& text, long long lo, long long hi) {
    long long v = 0;
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (text.empty() || r.ec != std::errc() || r.ptr != end)
        throw ParameterError(field, "'" + text + "' is not an integer");
    if (v < lo || v > hi)
        throw ParameterError(field, "'" + text + "' is outside [" + std::to_string(lo) + ", " +
                                        std::to_string(hi) + "]");
    return v;
}

} // namespace

double defaultIso(const render::VolumeScene& scene) {
    const double iso = scene.grid().getGridClass() == openvdb::GRID_LEVEL_SET ? 0.0 : 0.5;
    return std::clamp(iso, double(scene.minValue()), double(scene.maxValue()));
}

FrameRequest parseFrameRequest(const std::multimap<std::string, std::string>& fields,
                               const render::VolumeScene& scene, const std::string& defaultWindow) {
    std::map<std::string, std::string> f;
    for (const auto& [key, value] : fields) {
        if (!kFields.count(key))
            throw ParameterError(key, "unknown request field");
        if (!f.emplace(key, value).second)
            throw ParameterError(key, "given more than once");
    }
    auto get = [&f](const char* key) -> const std::string* {
        const auto it = f.find(key);
        return it == f.end() ? nullptr : &it->second;
    };

    FrameRequest r;
    if (const auto* s = get("mode"))
        r.mode = render::kModeNames.parse(*s);
    if (const auto* s = get("iso")) {
        r.iso = number("iso", *s, -HUGE_VAL, HUGE_VAL);
        if (r.iso < scene.minValue() || r.iso > scene.maxValue())
            throw ParameterError(
                "iso", "iso-value " + *s + " is outside the volume's value range [" +
                           shown(scene.minValue()) + ", " + shown(scene.maxValue()) + "]");
    } else {
        r.iso = defaultIso(scene);
    }
    if (const auto* s = get("w"))
        r.width = int(integer("w", *s, 1, kMaxFrameEdge));
    if (const auto* s = get("h"))
        r.height = int(integer("h", *s, 1, kMaxFrameEdge));
    if (const auto* s = get("proj")) {
        if (*s == "ortho")
            r.projection = render::Projection::Orthographic;
        else if (*s == "persp")
            r.projection = render::Projection::Perspective;
        else
            throw ParameterError("proj", "unknown projection '" + *s + "' (ortho or persp)");
    }
    if (const auto* s = get("az"))
        r.azimuth = number("az", *s, -3600.0, 3600.0);
    if (const auto* s = get("el"))
        r.elevation = number("el", *s, -89.0, 89.0);
    if (const auto* s = get("zoom"))
        r.zoom = number("zoom", *s, 1e-2, 1e2);
    if (const auto* s = get("fov"))
        r.fov = number("fov", *s, 1.0, 170.0);
    if (const auto* s = get("panx"))
        r.panX = number("panx", *s, -10.0, 10.0);
    if (const auto* s = get("pany"))
        r.panY = number("pany", *s, -10.0, 10.0);
    if (const auto* s = get("axis")) {
        if (*s == "x")
            r.axis = 0;
        else if (*s == "y")
            r.axis = 1;
        else if (*s == "z")
            r.axis = 2;
        else
            throw ParameterError("axis", "unknown axis '" + *s + "' (x, y or z)");
    }
    if (const auto* s = get("slice")) {
        const openvdb::CoordBBox box = scene.indexBounds();
        if (box.empty())
            throw ParameterError("slice", "the volume is empty: no slices");
        r.slice = int(integer("slice", *s, box.min()[r.axis], box.max()[r.axis]));
    }
    if (const auto* s = get("filter"))
        r.filter = render::kFilterNames.parse(*s);
    if (const auto* s = get("gradient"))
        r.gradient = render::kGradientNames.parse(*s);
    r.windowText = get("window") ? *get("window") : defaultWindow;
    if (!r.windowText.empty())
        r.window = render::parseWindow(r.windowText);
    if (const auto* s = get("lod")) {
        r.lod = int(integer("lod", *s, 0, kPreviewLevel));
    }
    if (const auto* s = get("format")) {
        if (*s == "png")
            r.format = FrameRequest::Format::Png;
        else if (*s == "jpeg")
            r.format = FrameRequest::Format::Jpeg;
        else
            throw ParameterError("format", "unknown format '" + *s + "' (png or jpeg)");
    }
    if (const auto* s = get("client")) {
        if (s->empty() || s->size() > 32)
            throw ParameterError("client", "must be 1..32 characters");
        for (char c : *s) {
            if (!std::isalnum(static_cast<unsigned char>(c)))
                throw ParameterError("client", "must be letters and digits");
        }
        r.client = *s;
    }
    if (const auto* s = get("seq")) {
        if (r.client.empty())
            throw ParameterError("seq", "needs a client");
        r.seq = std::uint64_t(integer("seq", *s, 0, (1LL << 53)));
    }
    return r;
}

FrameSetup frameSetup(const FrameRequest& r, const render::VolumeScene& scene) {
    FrameSetup out;
    render::CameraSettings& c = out.camera;
    c.projection = r.projection;
    c.width = r.width;
    c.height = r.height;
    c.azimuthDeg = r.azimuth;
    c.elevationDeg = r.elevation;
    c.zoom = r.zoom;
    c.fovDeg = r.fov;
    if ((r.panX != 0.0 || r.panY != 0.0) && !scene.empty()) {
        // A pan moves eye and look-at point together across the view; the frame stays the
        // one fitted to the centred view (fitting around the moved point would zoom out).
        const openvdb::BBoxd box = scene.worldBounds();
        const render::Camera centred(c, box);
        const double radius = 0.5 * (box.max() - box.min()).length();
        const render::Vec3d shift = (centred.right() * r.panX + centred.up() * r.panY) * radius;
        c.eye = centred.eye() + shift;
        c.lookAt = box.getCenter() + shift;
        if (r.projection == render::Projection::Orthographic)
            c.frame = centred.frameWidth() * r.zoom;
    }

    render::RenderSettings& s = out.settings;
    s.mode = r.mode;
    s.iso.iso = float(r.iso);
    s.iso.refineFilter = r.filter;
    s.gradient.kind = r.gradient;
    s.gradient.filter = r.filter;
    s.slice.axis = r.axis;
    s.slice.index = r.slice;
    s.slice.pixelPerVoxel = false;
    s.aovs = false; // a frame is sent as colour only
    if (!render::isIsoMode(r.mode))
        s.window = r.window;
    if (scene.grid().getGridClass() == openvdb::GRID_LEVEL_SET && render::isIsoMode(r.mode))
        s.levelSet = true;
    return out;
}

} // namespace scanvdb::view
