#include <scanvdb/core/CheckedFile.h>
#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using scanvdb::core::CheckedFile;
using scanvdb::core::OutputSet;
using scanvdb::core::PendingOutput;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void put(PendingOutput& out, const std::string& text) {
    out.open().write(text.data(), text.size());
    out.finish();
}

std::size_t entries(const fs::path& dir) {
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

/// The PID of a process that has ended (and been reaped).
pid_t deadPid() {
    const pid_t pid = ::fork();
    if (pid == 0)
        ::_exit(0);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return pid;
}

} // namespace

TEST(OutputSet, CommitsAllTogether) {
    scanvdb::test::ScratchDir dir("outset");
    {
        OutputSet set(false);
        put(set.add(dir / "a.txt"), "alpha");
        put(set.add(dir / "b.txt"), "beta");
        EXPECT_FALSE(fs::exists(dir / "a.txt"));
        EXPECT_FALSE(fs::exists(dir / "b.txt"));
        set.commit();
    }
    EXPECT_EQ(slurp(dir / "a.txt"), "alpha");
    EXPECT_EQ(slurp(dir / "b.txt"), "beta");
    EXPECT_EQ(entries(dir.path()), 2u); // no temporary left
}

TEST(OutputSet, UncommittedLeavesNothingAndKeepsExisting) {
    scanvdb::test::ScratchDir dir("outset");
    std::ofstream(dir / "old.txt") << "old";
    EXPECT_THROW(OutputSet(false).add(dir / "old.txt"), scanvdb::OutputExistsError);
    {
        OutputSet set(true);
        put(set.add(dir / "old.txt"), "new");
        set.add(dir / "other.txt"); // never written: the run failed
        EXPECT_THROW(set.commit(), scanvdb::Error);
    }
    EXPECT_EQ(slurp(dir / "old.txt"), "old");
    EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(OutputSet, TargetThatAppearsMeanwhileIsNotOverwritten) {
    scanvdb::test::ScratchDir dir("outset");
    {
        OutputSet set(false);
        put(set.add(dir / "first.txt"), "mine");
        put(set.add(dir / "race.txt"), "mine");
        std::ofstream(dir / "race.txt") << "theirs"; // another run finished first
        EXPECT_THROW(set.commit(), scanvdb::Error);
    }
    EXPECT_EQ(slurp(dir / "race.txt"), "theirs");
    // The set is all or nothing: the output already moved into place was taken back.
    EXPECT_FALSE(fs::exists(dir / "first.txt"));
    EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(OutputSet, OverwriteFailureRestoresReplacedTargets) {
    scanvdb::test::ScratchDir dir("outset");
    std::ofstream(dir / "a.txt") << "old a";
    fs::create_directory(dir / "sub");
    {
        OutputSet set(true);
        put(set.add(dir / "a.txt"), "new a");
        put(set.add(dir / "sub" / "b.txt"), "new b");
        fs::remove_all(dir / "sub"); // b can no longer be placed
        EXPECT_THROW(set.commit(), scanvdb::Error);
    }
    EXPECT_EQ(slurp(dir / "a.txt"), "old a");
    EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(OutputSet, RefusesNonRegularTargetsEvenWhenOverwriting) {
    scanvdb::test::ScratchDir dir("outset");
    ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
    std::ofstream(dir / "real.txt") << "real";
    fs::create_symlink("real.txt", dir / "link.txt");
    fs::create_symlink("missing.txt", dir / "dangling.txt");
    fs::create_directory(dir / "d");
    for (const char* name : {"fifo", "link.txt", "dangling.txt", "d"}) {
        OutputSet set(true);
        EXPECT_THROW(set.add(dir / name), scanvdb::Error) << name;
    }
    OutputSet set(true);
    EXPECT_THROW(set.add("/dev/null"), scanvdb::Error);
    EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
    EXPECT_TRUE(fs::is_symlink(dir / "link.txt"));
    EXPECT_EQ(slurp(dir / "real.txt"), "real");
}

TEST(OutputSet, RefusesTheSameFileTwice) {
    scanvdb::test::ScratchDir dir("outset");
    OutputSet set(true);
    set.add(dir / "x.vdb");
    EXPECT_THROW(set.add(dir.path() / "." / "x.vdb"), scanvdb::Error);
    std::ofstream(dir / "h1") << "h";
    fs::create_hard_link(dir / "h1", dir / "h2");
    set.add(dir / "h1");
    EXPECT_THROW(set.add(dir / "h2"), scanvdb::Error); // one file, two names
    EXPECT_THROW(set.add(dir / "nodir" / "y.vdb"), scanvdb::Error);
}

TEST(OutputSet, RemovesStaleTemporariesOfDeadProcessesOnly) {
    scanvdb::test::ScratchDir dir("outset");
    const fs::path target = dir / "t.vdb";
    const fs::path dead = scanvdb::core::temporaryName(target, long(deadPid()), 3);
    const fs::path live = scanvdb::core::temporaryName(target, long(::getppid()), 0);
    const fs::path other = scanvdb::core::temporaryName(dir / "u.vdb", long(deadPid()), 0);
    for (const auto& p : {dead, live, other})
        std::ofstream(p) << "partial";
    EXPECT_EQ(dead.parent_path(), dir.path());
    EXPECT_EQ(dead.filename().string().front(), '.'); // hidden
    {
        OutputSet set(false);
        set.add(target);
        EXPECT_FALSE(fs::exists(dead));
        EXPECT_TRUE(fs::exists(live));  // its process still runs
        EXPECT_TRUE(fs::exists(other)); // another target's
    }
    fs::remove(live);
    fs::remove(other);
    EXPECT_EQ(entries(dir.path()), 0u);
}

TEST(CheckedFile, FullDeviceIsAnErrorNamingTheTarget) {
    CheckedFile f("/dev/full", "out.vdb");
    const std::string data(1 << 20, 'x');
    try {
        f.stream().write(data.data(), std::streamsize(data.size()));
        f.finish();
        FAIL() << "a write to a full device succeeded";
    } catch (const scanvdb::Error& e) {
        EXPECT_EQ(e.subject(), "out.vdb");
        EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(f.failed());
    EXPECT_THROW(f.finish(), scanvdb::Error); // the failure stays reported
}

TEST(CheckedFile, StreamSeeksLikeAFile) {
    scanvdb::test::ScratchDir dir("checked");
    {
        CheckedFile f(dir / "s.bin", "s.bin");
        std::ostream& os = f.stream();
        os << "0123456789";
        const auto end = os.tellp();
        EXPECT_EQ(std::streamoff(end), 10);
        os.seekp(2);
        os << "ab";
        os.seekp(end);
        os << "Z";
        f.finish();
    }
    EXPECT_EQ(slurp(dir / "s.bin"), "01ab456789Z");
}
