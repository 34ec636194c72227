#include <scanvdb/core/Error.h>
#include <scanvdb/core/AtomicOutput.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <fstream>

using scanvdb::core::AtomicOutput;
namespace fs = std::filesystem;

TEST(AtomicOutput, CommitMovesTempOntoTarget)
{
    scanvdb::test::ScratchDir dir("atomic");
    const fs::path target = dir / "out.txt";
    {
        AtomicOutput out(target, false);
        EXPECT_EQ(out.tempPath().extension(), ".txt");
        std::ofstream(out.tempPath()) << "hello";
        EXPECT_FALSE(fs::exists(target));
        out.commit();
    }
    std::ifstream in(target);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "hello");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

TEST(AtomicOutput, FailureLeavesNothingAndKeepsExisting)
{
    scanvdb::test::ScratchDir dir("atomic");
    const fs::path target = dir / "out.txt";
    std::ofstream(target) << "old";
    EXPECT_THROW(AtomicOutput(target, false), scanvdb::Error);
    {
        AtomicOutput out(target, true);
        std::ofstream(out.tempPath()) << "partial";
        // destroyed without commit: an error happened while writing
    }
    std::ifstream in(target);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "old");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}), 1);
}

TEST(AtomicOutput, RefusesMissingDirectory)
{
    scanvdb::test::ScratchDir dir("atomic");
    EXPECT_THROW(AtomicOutput(dir / "nope" / "out.vdb", true), scanvdb::Error);
}
