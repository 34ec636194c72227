#include <scanvdb/render/Window.h>

#include <scanvdb/core/Error.h>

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

} // namespace scanvdb::render
