/// Label lookup tables: the three layouts segmentation tools write, and the errors.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/LabelTable.h>

#include <gtest/gtest.h>

using namespace scanvdb;

TEST(LabelTable, CsvWithHeader) {
    const auto t =
        io::parseLabelTable("value,name\n1, liver ,extra\n\n# note\n12,kidney left\n", "t.csv");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.at(1), "liver");
    EXPECT_EQ(t.at(12), "kidney left");
}

TEST(LabelTable, ItkSnapQuotedNames) {
    const auto t = io::parseLabelTable("################################################\n"
                                       "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                                       "    7   255  128    0        1  1  1    \"Skull, outer\"\n",
                                       "snap.txt");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.at(0), "Clear Label");
    EXPECT_EQ(t.at(7), "Skull, outer"); // a comma inside quotes is part of the name
}

TEST(LabelTable, FreeSurferColourTable) {
    const auto t = io::parseLabelTable("#No. Label Name:  R   G   B   A\n"
                                       "0   Unknown       0   0   0   0\n"
                                       "17  Left-Hippocampus 220 216 20 0\n",
                                       "FreeSurferColorLUT.txt");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t.at(17), "Left-Hippocampus");
}

TEST(LabelTable, ErrorsNameTheLine) {
    try {
        io::parseLabelTable("1,a\nx,b\n", "bad.csv");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "bad.csv: line 2: 'x' is not an integer label value");
    }
    EXPECT_THROW(io::parseLabelTable("3 \"unterminated\n", "t"), Error);
    EXPECT_THROW(io::parseLabelTable("3,\n", "t"), Error);
    EXPECT_THROW(io::parseLabelTable("3,a\n3,b\n", "t"), Error);
    EXPECT_THROW(io::readLabelTable("/nonexistent/lut.csv"), Error);
}
