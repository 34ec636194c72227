#pragma once

/// @file Validators.h
/// @brief CLI11 validators whose messages state the rule in plain numbers.
///
/// CLI11's NonNegativeNumber and floating-point Range print their bounds with std::to_string
/// ("Value -1 not in range 0.000000 to 1797693134862...", a 309-digit number).

#include <CLI/CLI.hpp>

#include <charconv>
#include <string>

namespace scanvdb::cli {

/// Accepts whole numbers in [lo, hi]: "must be a whole number from LO to HI, got 'X'".
inline CLI::Validator wholeNumberIn(long lo, long hi) {
    return CLI::Validator(
        [lo, hi](std::string& text) -> std::string {
            long v = 0;
            const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec == std::errc() && ptr == text.data() + text.size() && v >= lo && v <= hi)
                return {};
            return "must be a whole number from " + std::to_string(lo) + " to " +
                   std::to_string(hi) + ", got '" + text + "'";
        },
        std::to_string(lo) + ".." + std::to_string(hi));
}

} // namespace scanvdb::cli
