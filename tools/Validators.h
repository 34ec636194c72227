#pragma once

/// @file Validators.h
/// @brief CLI11 validators whose messages state the rule in plain numbers.
///
/// CLI11's NonNegativeNumber and floating-point Range print their bounds with std::to_string
/// ("Value -1 not in range 0.000000 to 1797693134862...", a 309-digit number).

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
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

/// Accepts finite numbers in [lo, hi]: "must be a number from LO to HI, got 'X'" (%g bounds).
inline CLI::Validator numberIn(double lo, double hi) {
    auto text = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%g", v);
        return std::string(buf);
    };
    const std::string rule = "must be a number from " + text(lo) + " to " + text(hi);
    return CLI::Validator(
        [lo, hi, rule](std::string& input) -> std::string {
            double v = 0;
            const char* first = input.data() + (!input.empty() && input[0] == '+');
            const auto [ptr, ec] = std::from_chars(first, input.data() + input.size(), v);
            if (ec == std::errc() && ptr == input.data() + input.size() && std::isfinite(v) &&
                v >= lo && v <= hi)
                return {};
            return rule + ", got '" + input + "'";
        },
        text(lo) + ".." + text(hi));
}

} // namespace scanvdb::cli
