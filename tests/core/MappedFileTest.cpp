/// core::releaseMappedPages against the kernel's own count of the process's file-backed
/// resident pages (RssFile in /proc/self/status): a mapping another piece of code made, read
/// through, leaves the resident set when released, and reads back the same bytes afterwards.

#include <scanvdb/core/MappedFile.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

using namespace scanvdb;

namespace {

/// This process's resident file-backed pages, in bytes.
std::size_t rssFile() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "RssFile:") {
            std::size_t kb = 0;
            status >> kb;
            return kb * 1024;
        }
        status.ignore(1 << 20, '\n');
    }
    ADD_FAILURE() << "no RssFile in /proc/self/status";
    return 0;
}

} // namespace

TEST(MappedFile, ReleaseMappedPagesDropsAnotherMappingsPagesAndKeepsItsBytes) {
    test::ScratchDir dir("mapped");
    const auto path = dir / "data.bin";
    constexpr std::size_t kSize = std::size_t(32) << 20;
    std::vector<unsigned char> bytes(kSize);
    for (std::size_t i = 0; i < kSize; ++i)
        bytes[i] = static_cast<unsigned char>((i * 2654435761u) >> 13);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(kSize));

    // Mapped here as OpenVDB maps a file it loads lazily: read-only, not through MappedFile.
    const int fd = ::open(path.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    void* p = ::mmap(nullptr, kSize, PROT_READ, MAP_SHARED, fd, 0);
    ASSERT_NE(p, MAP_FAILED);
    const auto* data = static_cast<const unsigned char*>(p);
    auto sum = [&] {
        std::size_t s = 0;
        for (std::size_t i = 0; i < kSize; i += 512)
            s += data[i];
        return s;
    };
    std::size_t want = 0;
    for (std::size_t i = 0; i < kSize; i += 512)
        want += bytes[i];

    EXPECT_EQ(sum(), want); // every page read: resident
    const std::size_t touched = rssFile();
    EXPECT_EQ(core::releaseMappedPages(path), kSize);
    const std::size_t after = rssFile();
    EXPECT_GE(touched, after + kSize - (std::size_t(1) << 20))
        << "resident file pages " << touched << " before, " << after << " after";
    EXPECT_EQ(sum(), want); // the same bytes, faulted back in
    EXPECT_GE(rssFile(), after + kSize - (std::size_t(1) << 20));

    // Another file's mappings, and a missing file: nothing.
    EXPECT_EQ(core::releaseMappedPages(dir / "missing.bin"), 0u);
    ::munmap(p, kSize);
    ::close(fd);
    EXPECT_EQ(core::releaseMappedPages(path), 0u); // no mapping left
}
