#include "BenchSupport.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace scanvdb::bench {

Measurement measureInChild(const std::function<WorkResult()>& work, int repeats) {
    int fds[2];
    if (::pipe(fds) != 0)
        throw std::runtime_error("pipe failed");
    const pid_t pid = ::fork();
    if (pid < 0)
        throw std::runtime_error("fork failed");
    if (pid == 0) {
        ::close(fds[0]);
        std::vector<double> times;
        WorkResult result;
        for (int r = 0; r < repeats; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            result = work();
            times.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(times.begin(), times.end());
        const double out[4] = {times[times.size() / 2], times.front(), result.checksum,
                               result.outputBytes};
        if (::write(fds[1], out, sizeof(out)) != ssize_t(sizeof(out)))
            ::_exit(2);
        ::_exit(0);
    }
    ::close(fds[1]);
    double in[4] = {0, 0, 0, 0};
    const ssize_t got = ::read(fds[0], in, sizeof(in));
    ::close(fds[0]);
    int status = 0;
    struct rusage usage {};
    ::wait4(pid, &status, 0, &usage);
    if (got != ssize_t(sizeof(in)) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error("benchmark child failed");
    return Measurement{in[0], in[1], usage.ru_maxrss, WorkResult{in[2], in[3]}};
}

std::string formatSeconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.3f s", s);
    return buf;
}

std::string formatMiB(double kib) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.0f MiB", kib / 1024.0);
    return buf;
}

} // namespace scanvdb::bench
