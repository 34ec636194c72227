#pragma once

/// @file OptionParsing.h
/// @brief Strict parsers for the CLI's compound values ("256x256", "1,1,2.5").
///
/// Every number is parsed whole with std::from_chars: trailing garbage, empty fields, NaN and
/// Inf are errors, never a silent 0 (the atof fault of older tools).

#include <array>
#include <string>
#include <utility>

namespace scanvdb::cli {

/// "WxH" with positive integers. Throws scanvdb::Error naming @a option.
std::pair<int, int> parseSize(const std::string& text, const std::string& option);

/// N comma-separated finite numbers. Throws scanvdb::Error naming @a option.
template <std::size_t N>
std::array<double, N> parseNumbers(const std::string& text, const std::string& option);

/// One finite number.
double parseNumber(const std::string& text, const std::string& option);

} // namespace scanvdb::cli
