/// @file MappingFault.cpp
/// @brief The SIGBUS handler: the file behind the faulting address, from /proc/self/maps, read
/// and parsed with async-signal-safe calls only (open, read, write, unlink, _exit).

#include <scanvdb/core/MappingFault.h>

#include <scanvdb/core/OutputSet.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <unistd.h>

namespace scanvdb::core {

namespace {

const char* gProgram = "scanvdb";

/// Reads a hexadecimal number at @a p, moving @a p past it; false if there is none.
bool parseHex(const char*& p, std::uintptr_t& out) {
    out = 0;
    const char* start = p;
    for (;; ++p) {
        const char c = *p;
        int d;
        if (c >= '0' && c <= '9')
            d = c - '0';
        else if (c >= 'a' && c <= 'f')
            d = c - 'a' + 10;
        else
            break;
        out = out * 16 + std::uintptr_t(d);
    }
    return p != start;
}

/// For one line of /proc/self/maps ("start-end perms offset dev inode   path"): true, with
/// the path copied into @a out, when the mapping holds @a addr and is of a file.
bool matchLine(const char* line, std::uintptr_t addr, char* out, std::size_t cap) {
    const char* p = line;
    std::uintptr_t start = 0, end = 0;
    if (!parseHex(p, start) || *p++ != '-' || !parseHex(p, end))
        return false;
    if (addr < start || addr >= end)
        return false;
    // Skip the four fields after the range, then the spaces before the path.
    for (int field = 0; field < 4; ++field) {
        while (*p == ' ')
            ++p;
        while (*p && *p != ' ')
            ++p;
    }
    while (*p == ' ')
        ++p;
    if (*p != '/')
        return false;
    const std::size_t n = std::min(std::strlen(p), cap - 1);
    std::memcpy(out, p, n);
    out[n] = '\0';
    return true;
}

/// The path of the file mapped at @a addr into @a out; false if no file is mapped there.
bool mappedPath(std::uintptr_t addr, char* out, std::size_t cap) {
    const int fd = ::open("/proc/self/maps", O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return false;
    char buf[4096], line[4096];
    std::size_t len = 0;
    bool found = false;
    while (!found) {
        const ssize_t n = ::read(fd, buf, sizeof(buf));
        if (n <= 0)
            break;
        for (ssize_t i = 0; i < n && !found; ++i) {
            if (buf[i] != '\n') {
                if (len + 1 < sizeof(line))
                    line[len++] = buf[i];
                continue;
            }
            line[len] = '\0';
            found = matchLine(line, addr, out, cap);
            len = 0;
        }
    }
    ::close(fd);
    return found;
}

void writeAll(const char* text) {
    std::size_t left = std::strlen(text);
    while (left > 0) {
        const ssize_t n = ::write(STDERR_FILENO, text, left);
        if (n <= 0)
            return;
        text += n;
        left -= std::size_t(n);
    }
}

/// Set by the first thread to report a fault: threads reading the same mapping fault together,
/// and the run ends in one line.
std::atomic<bool> gReporting{false};

extern "C" void onBusError(int sig, siginfo_t* info, void*) {
    char path[4096];
    if (info && info->si_code == BUS_ADRERR &&
        mappedPath(reinterpret_cast<std::uintptr_t>(info->si_addr), path, sizeof(path))) {
        if (gReporting.exchange(true)) {
            for (;;)
                ::pause(); // the first thread's _exit ends this one too
        }
        removeAllTemporaries();
        writeAll(gProgram);
        writeAll(": ");
        writeAll(path);
        writeAll(": the file became shorter while it was being read (another program truncated "
                 "or rewrote it in place)\n");
        ::_exit(1);
    }
    // Not a read past a mapped file's end: die of the signal, as without the handler.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

} // namespace

void installMappingFaultReport(const char* program) {
    static std::once_flag once;
    std::call_once(once, [program] {
        gProgram = program;
        struct sigaction sa;
        std::memset(&sa, 0, sizeof(sa));
        sa.sa_sigaction = onBusError;
        sa.sa_flags = SA_SIGINFO;
        sigemptyset(&sa.sa_mask);
        ::sigaction(SIGBUS, &sa, nullptr);
    });
}

} // namespace scanvdb::core
