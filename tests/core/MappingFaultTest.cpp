/// @file MappingFaultTest.cpp
/// @brief core::installMappingFaultReport against the kernel's own answer to a read past the
/// end of a mapped file that shrank: a SIGBUS, which the handler turns into one line naming
/// the file, exit status 1 and no temporaries left; any other SIGBUS still kills.

#include <scanvdb/core/MappedFile.h>
#include <scanvdb/core/MappingFault.h>
#include <scanvdb/core/OutputSet.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

/// A file of @a pages pages of 'x'.
void writePages(const fs::path& path, int pages) {
    std::ofstream(path, std::ios::binary)
        << std::string(std::size_t(pages) * std::size_t(::sysconf(_SC_PAGESIZE)), 'x');
}

std::size_t temporaries(const fs::path& dir) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir))
        n += e.path().filename().string().find(".scanvdb-tmp") != std::string::npos;
    return n;
}

} // namespace

TEST(MappingFault, AReadPastAShrunkFilesEndIsOneLineNamingTheFile) {
    // The death tests fork (gtest's default style here): the child works in this scratch
    // directory, which the parent then looks at.
    test::ScratchDir dir("mapping-fault");
    const fs::path input = dir / "input.bin";
    writePages(input, 4);
    const fs::path target = dir / "out.png";
    // The expected line, as a regular expression (the scratch path holds no special
    // characters but the dots).
    std::string name = input.string();
    for (std::size_t at = 0; (at = name.find('.', at)) != std::string::npos; at += 2)
        name.insert(at, "\\");
    const std::string line = "^prog: " + name + ": the file became shorter while it was being read";
    EXPECT_EXIT(
        {
            core::installMappingFaultReport("prog");
            core::OutputSet outputs(false);
            core::PendingOutput& out = outputs.add(target);
            out.open().write("half a picture", 14);
            const core::MappedFile mapped(input);
            volatile unsigned char first = mapped.data()[0];
            (void)first;
            // Another program truncates the file in place; the last page has no file behind it.
            fs::resize_file(input, 10);
            volatile unsigned char last = mapped.data()[mapped.size() - 1];
            (void)last;
            std::_Exit(0); // not reached
        },
        ::testing::ExitedWithCode(1), line);
    // The child's temporary of out.png went with it, and no output appeared.
    EXPECT_EQ(temporaries(dir.path()), 0u);
    EXPECT_FALSE(fs::exists(target));
    // The file is what the "other program" left: the handler only reads.
    EXPECT_EQ(fs::file_size(input), 10u);
}

TEST(MappingFault, ThreadsThatFaultTogetherEndTheRunInOneLine) {
    // Worker threads decoding leaves fault on the same shortened file at once: each enters the
    // handler, and the run still ends in one line. The handler of the first reads
    // /proc/self/maps before it writes, long enough for the others to be in it too.
    test::ScratchDir dir("mapping-fault-threads");
    const fs::path input = dir / "input.bin";
    writePages(input, 16);
    // One line and nothing else: no newline inside the match, and the end of stderr after it.
    const std::string line = "^prog: [^\n]*input\\.bin: the file became shorter while it "
                             "was being read [^\n]*\n$";
    EXPECT_EXIT(
        {
            core::installMappingFaultReport("prog");
            const core::MappedFile mapped(input);
            const std::size_t page = std::size_t(::sysconf(_SC_PAGESIZE));
            fs::resize_file(input, 10);
            std::atomic<int> ready{0};
            std::vector<std::thread> threads;
            for (int t = 0; t < 4; ++t)
                threads.emplace_back([&, t] {
                    ++ready;
                    while (ready.load() < 4) {
                    }
                    volatile unsigned char byte = mapped.data()[(2 + 3 * std::size_t(t)) * page];
                    (void)byte;
                });
            for (auto& th : threads)
                th.join();
            std::_Exit(0); // not reached
        },
        ::testing::ExitedWithCode(1), line);
}

TEST(MappingFault, AnyOtherBusErrorStillKills) {
    // A SIGBUS that no read of a mapped file caused (here, raised): the default action.
    EXPECT_EXIT(
        {
            core::installMappingFaultReport("prog");
            std::raise(SIGBUS);
            std::_Exit(0); // not reached
        },
        ::testing::KilledBySignal(SIGBUS), "");
}
