#include <scanvdb/render/Window.h>

#include <scanvdb/core/Error.h>

#include <charconv>
#include <cmath>

namespace scanvdb::render {

std::array<float, 2> windowFromLevelWidth(double level, double width) {
    if (!std::isfinite(level) || !std::isfinite(width) || !(width > 0.0))
        throw ParameterError("window", "a window needs a finite level and a positive width");
    return {float(level - width / 2.0), float(level + width / 2.0)};
}

std::array<float, 2> windowPreset(const std::string& name) {
    // Level, width in Hounsfield units.
    struct Preset {
        const char* name;
        double level, width;
    };
    static const Preset kPresets[] = {{"bone", 400.0, 1800.0},
                                      {"soft", 40.0, 400.0},
                                      {"lung", -600.0, 1500.0},
                                      {"brain", 40.0, 80.0}};
    for (const Preset& p : kPresets)
        if (name == p.name)
            return windowFromLevelWidth(p.level, p.width);
    throw ParameterError("window",
                         "unknown window '" + name + "' (bone, soft, lung, brain, or LEVEL,WIDTH)");
}

std::array<float, 2> parseWindow(const std::string& text) {
    const std::size_t comma = text.find(',');
    if (comma == std::string::npos)
        return windowPreset(text);
    double lw[2] = {0.0, 0.0};
    const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
    for (int n = 0; n < 2; ++n) {
        const std::string& p = parts[n];
        const char* end = p.data() + p.size();
        const auto r = std::from_chars(p.data(), end, lw[n]);
        if (p.empty() || r.ec != std::errc() || r.ptr != end)
            throw ParameterError("window", "'" + text +
                                               "' is neither a preset (bone, soft, "
                                               "lung, brain) nor LEVEL,WIDTH");
    }
    return windowFromLevelWidth(lw[0], lw[1]);
}

} // namespace scanvdb::render
