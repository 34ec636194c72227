#pragma once

/// @file OptionParsing.h
/// @brief Strict parsers for the CLI's numbers and compound values ("256x256", "1,1,2.5"), the
/// CLI11 validators built on them, and enum options read through the library's name tables.
///
/// Every number is parsed whole with std::from_chars: trailing garbage, empty fields, NaN and
/// Inf are errors, never a silent 0 (the atof fault of older tools). Range checks state the
/// rule in plain numbers (CLI11's own NonNegativeNumber and floating-point Range print their
/// bounds with std::to_string: "Value -1 not in range 0.000000 to 1797693134862...", a
/// 309-digit number).

#include <scanvdb/core/Error.h>
#include <scanvdb/core/NameTable.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace scanvdb::cli {

/// "WxH" with positive integers. Throws scanvdb::Error naming @a option.
std::pair<int, int> parseSize(const std::string& text, const std::string& option);

/// N comma-separated finite numbers. Throws scanvdb::Error naming @a option.
template <std::size_t N>
std::array<double, N> parseNumbers(const std::string& text, const std::string& option);

/// One finite number.
double parseNumber(const std::string& text, const std::string& option);

/// CLI11 validators over the strict parsers (the message is the parser's): one finite number,
/// X,Y,Z, A,B, and WxH.
extern const CLI::Validator kFinite;
extern const CLI::Validator kVec3;
extern const CLI::Validator kPair;
extern const CLI::Validator kSize;

/// Accepts whole numbers in [lo, hi]: "must be a whole number from LO to HI, got 'X'".
CLI::Validator wholeNumberIn(long lo, long hi);

/// Accepts finite numbers in [lo, hi]: "must be a number from LO to HI, got 'X'" (bounds
/// printed with %g).
CLI::Validator numberIn(double lo, double hi);
/// Accepts finite numbers above 0: "must be a number above 0, got 'X'" (CLI11's own
/// PositiveNumber prints its bound as a 309-digit number).
extern const CLI::Validator kPositive;

/// The value of @a table named @a name in any case (`--world lps` is LPS); throws the table's
/// ParameterError, listing the names, for anything else.
template <typename Enum, std::size_t N>
Enum parseAnyCase(const core::NameTable<Enum, N>& table, const std::string& name) {
    for (const auto& [value, spelled] : table.entries())
        if (CLI::detail::to_lower(name) == CLI::detail::to_lower(spelled))
            return value;
    return table.parse(name);
}

/// Adds option @a flag that stores into @a target the value named by @a table; its choices and
/// its --help text come from the table, less the values in @a withheld (ones the library takes
/// from its own callers but a user has no use for, such as io::ChannelChoice::Rgb, which only
/// the colour pass asks for). @a target may be a std::optional<Enum>, which then tells whether
/// the option was given.
template <typename Target, typename Enum, std::size_t N>
CLI::Option* addEnumOption(CLI::App* app, const std::string& flag, Target& target,
                           const core::NameTable<Enum, N>& table, const std::string& help,
                           const std::vector<Enum>& withheld = {}) {
    std::vector<std::string> offered;
    for (const auto& [value, spelled] : table.entries())
        if (std::find(withheld.begin(), withheld.end(), value) == withheld.end())
            offered.emplace_back(spelled);
    CLI::Option* option =
        app->add_option_function<std::string>(
               flag,
               [&target, &table](const std::string& name) { target = parseAnyCase(table, name); },
               help)
            ->check(CLI::IsMember(offered, CLI::ignore_case));
    if constexpr (std::is_same_v<Target, Enum>)
        option->default_str(table.name(target));
    return option;
}

} // namespace scanvdb::cli
