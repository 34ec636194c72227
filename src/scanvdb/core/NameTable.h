#pragma once

/// @file NameTable.h
/// @brief One table of names per enum: parsing, printing, the CLI's choices and its --help
/// all read the same list, so a new value is added in one place.
///
/// Each enum's table sits beside the enum as an `inline constexpr` object, e.g.
/// `render::kModeNames.parse("phong")`, `render::kModeNames.name(Mode::Phong)`. The table also
/// names the library parameter the enum sets, so a bad name is a ParameterError that the CLI
/// reports under its flag.

#include <scanvdb/core/Error.h>

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace scanvdb::core {

template <typename Enum, std::size_t N> class NameTable {
public:
    using Entry = std::pair<Enum, const char*>;

    /// @param parameter the library parameter the enum sets (for ParameterError)
    /// @param noun      what one value is called in messages ("filter", "refinement")
    constexpr NameTable(const char* parameter, const char* noun, std::array<Entry, N> entries)
        : mParameter(parameter), mNoun(noun), mEntries(entries) {}

    /// The value named @a text (exact, case-sensitive). Throws ParameterError listing the
    /// names otherwise.
    Enum parse(std::string_view text) const {
        for (const auto& [value, name] : mEntries)
            if (text == name)
                return value;
        throw ParameterError(mParameter, "unknown " + std::string(mNoun) + " '" +
                                             std::string(text) + "' (expected " + list() + ")");
    }

    /// The name of @a value; every enumerator has one (a missing one is a programming error,
    /// caught by each enum's test that walks its table).
    const char* name(Enum value) const {
        for (const auto& [v, name] : mEntries)
            if (v == value)
                return name;
        return "?";
    }

    /// The names in table order (for the CLI's choices and the viewer's menus).
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        for (const auto& entry : mEntries)
            out.emplace_back(entry.second);
        return out;
    }

    /// "a, b or c", for messages and --help.
    std::string list() const {
        std::string out;
        for (std::size_t i = 0; i < N; ++i) {
            if (i > 0)
                out += (i + 1 == N) ? " or " : ", ";
            out += mEntries[i].second;
        }
        return out;
    }

    constexpr const std::array<Entry, N>& entries() const { return mEntries; }
    const char* parameter() const { return mParameter; }

private:
    const char* mParameter;
    const char* mNoun;
    std::array<Entry, N> mEntries;
};

} // namespace scanvdb::core
