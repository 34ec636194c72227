#pragma once

/// @file FileName.h
/// @brief File names compared as users type them: extensions in any case (`.PNG`, `.Nii.Gz`).

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <string_view>

namespace scanvdb::core {

/// @a text in lower case (ASCII).
inline std::string lowercase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return text;
}

/// The extension of @a path in lower case, with its dot (".png"; "" when there is none).
inline std::string lowerExtension(const std::filesystem::path& path) {
    return lowercase(path.extension().string());
}

/// True when @a path ends with @a suffix, in any case (@a suffix given in lower case), so that
/// double extensions such as ".nii.gz" can be asked for.
inline bool hasSuffix(const std::string& path, std::string_view suffix) {
    const std::string p = lowercase(path);
    return p.size() >= suffix.size() &&
           p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0;
}

} // namespace scanvdb::core
