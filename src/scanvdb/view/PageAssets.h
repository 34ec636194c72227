#pragma once

/// @file PageAssets.h
/// @brief The viewer's page (HTML, CSS, JavaScript under src/scanvdb/view/page/), compiled
/// into the library at build time so the files stay editable and nothing is fetched at run time.

#include <cstddef>
#include <string_view>

namespace scanvdb::view {

struct PageAsset {
    std::string_view name;     ///< file name, e.g. "index.html"
    std::string_view mimeType; ///< from the extension
    std::string_view content;
};

/// The embedded file named @a name, or nullptr.
const PageAsset* findPageAsset(std::string_view name);

} // namespace scanvdb::view
