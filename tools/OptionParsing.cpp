#include "OptionParsing.h"

#include <scanvdb/core/Error.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace scanvdb::cli {

namespace {

bool parseDouble(const std::string& s, double& out) {
    if (s.empty())
        return false;
    const char* first = s.data();
    if (*first == '+' && ++first != s.data() + s.size() && *first == '-')
        return false; // "+-1"
    const auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

/// A whole integer of type @a Int (a leading '-' is allowed, a '+' is not).
template <typename Int> bool parseInt(const std::string& s, Int& out) {
    if (s.empty())
        return false;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
}

/// @a v as printf's %g writes it.
std::string shortNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
}

} // namespace

std::pair<int, int> parseSize(const std::string& text, const std::string& option) {
    const std::size_t x = text.find_first_of("xX");
    int w = 0, h = 0;
    if (x == std::string::npos || !parseInt(text.substr(0, x), w) ||
        !parseInt(text.substr(x + 1), h) || w <= 0 || h <= 0)
        throw Error(option, "expected WxH with positive integers, got '" + text + "'");
    return {w, h};
}

double parseNumber(const std::string& text, const std::string& option) {
    double v = 0;
    if (!parseDouble(text, v))
        throw Error(option, "expected a finite number, got '" + text + "'");
    return v;
}

template <std::size_t N>
std::array<double, N> parseNumbers(const std::string& text, const std::string& option) {
    std::array<double, N> out{};
    std::size_t pos = 0;
    for (std::size_t i = 0; i < N; ++i) {
        const std::size_t comma = text.find(',', pos);
        const bool last = i + 1 == N;
        if (last != (comma == std::string::npos) ||
            !parseDouble(text.substr(pos, last ? std::string::npos : comma - pos), out[i]))
            throw Error(option, "expected " + std::to_string(N) +
                                    " comma-separated finite numbers, got '" + text + "'");
        pos = comma + 1;
    }
    return out;
}

template std::array<double, 2> parseNumbers<2>(const std::string&, const std::string&);
template std::array<double, 3> parseNumbers<3>(const std::string&, const std::string&);
template std::array<double, 4> parseNumbers<4>(const std::string&, const std::string&);

namespace {

template <typename Parse>
CLI::Validator strictValidator(Parse parse, const std::string& description) {
    return CLI::Validator(
        [parse](std::string& text) -> std::string {
            try {
                parse(text);
            } catch (const Error& e) {
                return e.what();
            }
            return {};
        },
        description);
}

} // namespace

const CLI::Validator kFinite =
    strictValidator([](const std::string& s) { parseNumber(s, "value"); }, "FINITE");
const CLI::Validator kVec3 =
    strictValidator([](const std::string& s) { parseNumbers<3>(s, "value"); }, "X,Y,Z");
const CLI::Validator kPair =
    strictValidator([](const std::string& s) { parseNumbers<2>(s, "value"); }, "A,B");
const CLI::Validator kSize =
    strictValidator([](const std::string& s) { parseSize(s, "value"); }, "WxH");

CLI::Validator wholeNumberIn(long lo, long hi) {
    return CLI::Validator(
        [lo, hi](std::string& text) -> std::string {
            long v = 0;
            if (parseInt(text, v) && v >= lo && v <= hi)
                return {};
            return "must be a whole number from " + std::to_string(lo) + " to " +
                   std::to_string(hi) + ", got '" + text + "'";
        },
        std::to_string(lo) + ".." + std::to_string(hi));
}

const CLI::Validator kPositive(
    [](std::string& text) -> std::string {
        double v = 0;
        if (parseDouble(text, v) && std::isfinite(v) && v > 0.0)
            return {};
        return "must be a number above 0, got '" + text + "'";
    },
    "POSITIVE");

CLI::Validator numberIn(double lo, double hi) {
    const std::string rule = "must be a number from " + shortNumber(lo) + " to " + shortNumber(hi);
    return CLI::Validator(
        [lo, hi, rule](std::string& text) -> std::string {
            double v = 0;
            if (parseDouble(text, v) && v >= lo && v <= hi)
                return {};
            return rule + ", got '" + text + "'";
        },
        shortNumber(lo) + ".." + shortNumber(hi));
}

} // namespace scanvdb::cli
