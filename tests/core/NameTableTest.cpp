/// @file NameTableTest.cpp
/// @brief Every enum's name table names every enumerator exactly once, and a bad name is a
/// ParameterError naming the table's parameter and listing the choices.

#include <scanvdb/core/NameTable.h>
#include <scanvdb/io/Geometry.h>
#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/RawReader.h>
#include <scanvdb/render/Camera.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/GridMetadata.h>

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace scanvdb;

namespace {

/// @a table has one entry per enumerator 0 .. @a last (enum classes here count from 0 without
/// gaps), distinct non-empty names, and refuses a name outside it the documented way.
template <typename Enum, std::size_t N>
void expectComplete(const core::NameTable<Enum, N>& table, Enum last) {
    SCOPED_TRACE(table.parameter());
    ASSERT_EQ(N, std::size_t(last) + 1) << "an enumerator has no name (or a name no enumerator)";
    std::set<int> values;
    std::set<std::string> names;
    for (const auto& [value, name] : table.entries()) {
        values.insert(int(value));
        names.insert(name);
        EXPECT_FALSE(std::string(name).empty());
        EXPECT_EQ(table.name(value), std::string(name));
    }
    EXPECT_EQ(values.size(), N);
    EXPECT_EQ(names.size(), N);
    try {
        table.parse("no-such-name");
        ADD_FAILURE() << "accepted an unknown name";
    } catch (const ParameterError& e) {
        EXPECT_EQ(e.parameter(), table.parameter());
        const std::string what = e.what();
        for (const auto& [value, name] : table.entries())
            EXPECT_NE(what.find(name), std::string::npos) << what;
    }
}

} // namespace

TEST(NameTable, EveryEnumNamesEveryValueOnce) {
    expectComplete(render::kModeNames, render::Mode::Phong);
    expectComplete(render::kRefineNames, render::Refine::Exact);
    expectComplete(render::kMarchNames, render::March::HddaRange);
    expectComplete(render::kFilterNames, render::FilterKind::Smooth);
    expectComplete(render::kGradientNames, render::GradientKind::HandFD);
    expectComplete(render::kProjectionNames, render::Projection::Perspective);
    expectComplete(render::kSweepParameterNames, render::Sweep::Parameter::Azimuth);
    expectComplete(store::kCompressionNames, store::Compression::None);
    expectComplete(io::kSampleTypeNames, io::SampleType::Float);
    expectComplete(io::kEndianNames, io::Endian::Big);
    expectComplete(io::kChannelNames, io::ChannelChoice::Rgb);
    expectComplete(io::kWorldFrameNames, io::WorldFrame::RAS);
    expectComplete(volume::kUpAxisNames, volume::UpAxis::Y);
}

TEST(NameTable, ListsNamesForMessagesAndMatchesExactly) {
    constexpr core::NameTable<int, 3> t{"p", "thing", {{{0, "a"}, {1, "b"}, {2, "c"}}}};
    EXPECT_EQ(t.list(), "a, b or c");
    EXPECT_EQ(t.names(), (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(t.parse("b"), 1);
    EXPECT_THROW(t.parse("B"), ParameterError); // case-sensitive: the CLI folds case itself
    EXPECT_THROW(t.parse(""), ParameterError);
    constexpr core::NameTable<int, 1> one{"p", "thing", {{{0, "only"}}}};
    EXPECT_EQ(one.list(), "only");
}
