/// @file OptionParsingTest.cpp
/// @brief The CLI's strict parsers and validators (tools/OptionParsing): each accepts exactly
/// the values its rule allows, returns them exactly, and refuses everything else with the
/// documented text, bounds included.

#include "OptionParsing.h"

#include <scanvdb/render/Camera.h>

#include <gtest/gtest.h>

#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <vector>

using namespace scanvdb;
using namespace scanvdb::cli;

namespace {

/// The message a parser throws for @a text ("" when it accepts it).
template <typename Parse> std::string errorOf(Parse parse, const std::string& text) {
    try {
        parse(text);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// What @a validator says about @a text ("" when it accepts it).
std::string check(const CLI::Validator& validator, std::string text) {
    return validator(text);
}

/// @a validator accepts each of @a good and refuses each of @a bad with "RULE, got 'X'".
void expectRule(const CLI::Validator& validator, std::initializer_list<std::string> good,
                std::initializer_list<std::string> bad, const std::string& rule) {
    for (const std::string& text : good)
        EXPECT_EQ(check(validator, text), "") << text;
    for (const std::string& text : bad)
        EXPECT_EQ(check(validator, text), rule + ", got '" + text + "'");
}

} // namespace

TEST(OptionParsing, SizeParsesBothSpellingsExactly) {
    EXPECT_EQ(parseSize("256x128", "--size"), std::make_pair(256, 128));
    EXPECT_EQ(parseSize("1X1", "--size"), std::make_pair(1, 1));
    EXPECT_EQ(parseSize("32768x2147483647", "--size"), std::make_pair(32768, 2147483647));
}

TEST(OptionParsing, SizeRefusesWhatIsNotTwoPositiveIntegers) {
    for (const std::string bad : {"", "256", "x256", "256x", "0x5", "5x0", "-5x5", "5x-5", "+5x5",
                                  "5.5x5", "5x5x5", "5 x5", "5x5 ", "2147483648x1", "axb"})
        EXPECT_EQ(errorOf([](const std::string& s) { parseSize(s, "--size"); }, bad),
                  "--size: expected WxH with positive integers, got '" + bad + "'");
}

TEST(OptionParsing, NumberParsesFiniteDecimalsExactly) {
    EXPECT_EQ(parseNumber("2.5", "--iso"), 2.5);
    EXPECT_EQ(parseNumber("+2.5", "--iso"), 2.5);
    EXPECT_EQ(parseNumber("-0.125", "--iso"), -0.125);
    EXPECT_EQ(parseNumber("1e-30", "--iso"), 1e-30);
    EXPECT_EQ(parseNumber("1.7976931348623157e308", "--iso"), std::numeric_limits<double>::max());
}

TEST(OptionParsing, NumberRefusesGarbageAndNonFinite) {
    for (const std::string bad :
         {"", " ", "abc", "1.5x", "1,5", "nan", "NaN", "inf", "-inf", "1e400", "++1", "+-1", " 1"})
        EXPECT_EQ(errorOf([](const std::string& s) { parseNumber(s, "--iso"); }, bad),
                  "--iso: expected a finite number, got '" + bad + "'");
}

TEST(OptionParsing, NumbersTakeExactlyTheirCount) {
    const auto v = parseNumbers<3>("1,-2.5,+3e2", "--spacing");
    EXPECT_EQ(v[0], 1.0);
    EXPECT_EQ(v[1], -2.5);
    EXPECT_EQ(v[2], 300.0);
    const auto p = parseNumbers<2>("0.25,0.75", "--window");
    EXPECT_EQ(p[0], 0.25);
    EXPECT_EQ(p[1], 0.75);
    for (const std::string bad :
         {"", "1,2", "1,2,3,4", "1,,3", ",2,3", "1,2,", "1,2,nan", "1;2;3", "1,2,3 ", "1,inf,3"})
        EXPECT_EQ(errorOf([](const std::string& s) { parseNumbers<3>(s, "--spacing"); }, bad),
                  "--spacing: expected 3 comma-separated finite numbers, got '" + bad + "'");
    EXPECT_EQ(errorOf([](const std::string& s) { parseNumbers<2>(s, "--window"); }, "1,2,3"),
              "--window: expected 2 comma-separated finite numbers, got '1,2,3'");
}

TEST(OptionParsing, StrictValidatorsCarryTheParsersMessages) {
    EXPECT_EQ(check(kFinite, "0.5"), "");
    EXPECT_EQ(check(kFinite, "nan"), "value: expected a finite number, got 'nan'");
    EXPECT_EQ(check(kVec3, "1,2,3"), "");
    EXPECT_EQ(check(kVec3, "1,2"), "value: expected 3 comma-separated finite numbers, got '1,2'");
    EXPECT_EQ(check(kPair, "1,2"), "");
    EXPECT_EQ(check(kPair, "1"), "value: expected 2 comma-separated finite numbers, got '1'");
    EXPECT_EQ(check(kSize, "64x48"), "");
    EXPECT_EQ(check(kSize, "64"), "value: expected WxH with positive integers, got '64'");
}

TEST(OptionParsing, WholeNumberInHoldsItsBoundsInclusive) {
    expectRule(wholeNumberIn(1, 1000000), {"1", "1000000", "500"},
               {"0", "1000001", "", "-1", "+5", "2.0", "1e3", "12a", "18446744073709551615"},
               "must be a whole number from 1 to 1000000");
    expectRule(wholeNumberIn(-3, 3), {"-3", "0", "3"}, {"-4", "4"},
               "must be a whole number from -3 to 3");
}

TEST(OptionParsing, NumberInHoldsItsBoundsInclusiveAndPrintsThemShort) {
    expectRule(numberIn(0.01, 16.0), {"0.01", "16", "+3.5", "1e1"},
               {"0.00999", "16.0001", "", "nan", "inf", "abc", "1,2", "3 ", "+-1"},
               "must be a number from 0.01 to 16");
    // %g bounds: no 309-digit number for a wide range.
    expectRule(numberIn(0.0, 1e300), {"0", "1e300"}, {"-1"}, "must be a number from 0 to 1e+300");
    expectRule(numberIn(-89.99, 89.99), {"-89.99", "89.99"}, {"90", "-90"},
               "must be a number from -89.99 to 89.99");
}

TEST(OptionParsing, EnumNamesParseInAnyCaseAndRefuseOthersWithTheChoices) {
    EXPECT_EQ(parseAnyCase(render::kProjectionNames, "ortho"), render::Projection::Orthographic);
    EXPECT_EQ(parseAnyCase(render::kProjectionNames, "PERSP"), render::Projection::Perspective);
    try {
        parseAnyCase(render::kProjectionNames, "fisheye");
        FAIL() << "fisheye parsed";
    } catch (const ParameterError& e) {
        EXPECT_EQ(e.parameter(), "projection");
        const std::string what = e.what();
        EXPECT_NE(what.find("fisheye"), std::string::npos) << what;
        EXPECT_NE(what.find("ortho"), std::string::npos) << what;
        EXPECT_NE(what.find("persp"), std::string::npos) << what;
    }
}

TEST(OptionParsing, EnumOptionStoresTheNamedValueAndRefusesOthers) {
    CLI::App app;
    render::Projection projection = render::Projection::Orthographic;
    std::optional<render::Projection> given;
    addEnumOption(&app, "--projection", projection, render::kProjectionNames, "projection");
    addEnumOption(&app, "--other", given, render::kProjectionNames, "optional projection");
    app.parse(std::vector<std::string>{"Persp", "--projection"}); // CLI11 reads it reversed
    EXPECT_EQ(projection, render::Projection::Perspective);
    EXPECT_FALSE(given.has_value());
    app.parse(std::vector<std::string>{"ORTHO", "--other"});
    ASSERT_TRUE(given.has_value());
    EXPECT_EQ(*given, render::Projection::Orthographic);
    EXPECT_THROW(app.parse(std::vector<std::string>{"fisheye", "--projection"}),
                 CLI::ValidationError);
}
