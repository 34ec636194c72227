/// @file LargeVdbBench.cpp
/// @brief `scanvdb_bench large --vdb PATH`: what `scanvdb info` and `scanvdb render` cost on a
/// large .vdb, run as a user runs them (the scanvdb executable beside this one): wall time,
/// the process's peak resident memory against the file's size, and how much of the file the
/// kernel had to read, counted as the file's pages in the page cache after a run that started
/// with none of them there (evicted with posix_fadvise; mincore counts them after).

#include "BenchCommands.h"
#include "BenchSupport.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace scanvdb::bench {

namespace {

namespace fs = std::filesystem;

struct ChildRun {
    double seconds = 0.0;
    long peakRssKiB = 0;
    int status = -1;
};

/// Runs @a args (argv[0] a path) with stdout and stderr to /dev/null; its wall time and peak RSS.
ChildRun runChild(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0)
        throw std::runtime_error("fork failed");
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ChildRun r;
    struct rusage usage {};
    ::wait4(pid, &r.status, 0, &usage);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peakRssKiB = usage.ru_maxrss;
    return r;
}

/// Drops the file's pages from the page cache (they are clean: nothing is writing it).
void evict(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0 || ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED) != 0)
        throw std::runtime_error("cannot evict " + path.string() + " from the page cache");
    ::close(fd);
}

/// Bytes of the file in the page cache.
double cachedBytes(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    struct stat st {};
    if (fd < 0 || ::fstat(fd, &st) != 0)
        throw std::runtime_error("cannot open " + path.string());
    const std::size_t size = std::size_t(st.st_size), page = std::size_t(::sysconf(_SC_PAGESIZE));
    void* map = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
    std::vector<unsigned char> resident((size + page - 1) / page);
    if (map == MAP_FAILED || ::mincore(map, size, resident.data()) != 0)
        throw std::runtime_error("cannot map " + path.string());
    std::size_t pages = 0;
    for (unsigned char c : resident)
        pages += c & 1;
    ::munmap(map, size);
    ::close(fd);
    return double(pages * page);
}

std::string fixed(double v, int digits) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
    return buf;
}

} // namespace

int runLargeVdbBench(const LargeVdbBenchOptions& o) {
    const fs::path vdb = o.vdb;
    const double fileBytes = double(fs::file_size(vdb));
    const std::string exe = (fs::read_symlink("/proc/self/exe").parent_path() / "scanvdb").string();
    const std::string png = (fs::path(o.workDir) / "large.png").string();
    fs::create_directories(o.workDir);
    const std::string size = std::to_string(o.size) + "x" + std::to_string(o.size);
    const std::vector<std::pair<std::string, std::vector<std::string>>> commands{
        {"info (default)", {exe, "info", vdb.string()}},
        {"info --quick", {exe, "info", "--quick", vdb.string()}},
        {"info --full", {exe, "info", "--full", vdb.string()}},
        {"render first " + size + " frame",
         {exe, "render", vdb.string(), "--size", size, "--force", "-o", png}},
    };
    std::cout << "### Large .vdb: " << vdb.string() << " (" << formatMiB(fileBytes / 1024.0)
              << ")\n\nCold: the file evicted from the page cache first; warm: run again at once. "
                 "Read: the file's bytes in the page cache after the cold run.\n\n"
              << "| command | cold wall | warm wall | peak RSS | peak RSS / file | read of "
                 "the file |\n|---|---:|---:|---:|---:|---:|\n";
    int failures = 0;
    for (const auto& [name, args] : commands) {
        evict(vdb);
        const ChildRun cold = runChild(args);
        const double read = cachedBytes(vdb);
        const ChildRun warm = runChild(args);
        const bool ok = WIFEXITED(cold.status) && WEXITSTATUS(cold.status) == 0 &&
                        WIFEXITED(warm.status) && WEXITSTATUS(warm.status) == 0;
        failures += ok ? 0 : 1;
        std::cout << "| " << name << (ok ? "" : " (FAILED)") << " | " << formatSeconds(cold.seconds)
                  << " | " << formatSeconds(warm.seconds) << " | "
                  << formatMiB(double(warm.peakRssKiB)) << " | "
                  << fixed(double(warm.peakRssKiB) * 1024.0 / fileBytes, 2) << "x | "
                  << fixed(100.0 * read / fileBytes, 1) << "% |\n";
    }
    return failures == 0 ? 0 : 1;
}

} // namespace scanvdb::bench
