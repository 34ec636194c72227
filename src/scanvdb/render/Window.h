#pragma once

/// @file Window.h
/// @brief Display windows: which value range a slice, X-ray or MIP shows from black to white.
///
/// Radiology states a window as a level (its centre) and a width, in the data's units
/// (Hounsfield units for CT): values below level - width/2 are black, above level + width/2
/// white. The named presets are the usual CT ones.

#include <array>
#include <string>

namespace scanvdb::render {

/// [lower, upper] from a level and a width. Throws ParameterError("window", ...) unless both
/// are finite and the width positive.
std::array<float, 2> windowFromLevelWidth(double level, double width);

/// A named CT preset: bone, soft, lung or brain. Throws ParameterError("window", ...) for
/// another name.
std::array<float, 2> windowPreset(const std::string& name);

/// A window as a person writes it: a preset name, or LEVEL,WIDTH (two finite numbers). Throws
/// ParameterError("window", ...) for anything else.
std::array<float, 2> parseWindow(const std::string& text);

/// Grey in [0, 1] of @a v in @a window (clamped).
inline float windowGrey(const std::array<float, 2>& window, float v) {
    const float g = (v - window[0]) / (window[1] - window[0]);
    return g < 0.f ? 0.f : g > 1.f ? 1.f : g;
}

} // namespace scanvdb::render
