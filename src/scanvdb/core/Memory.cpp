#include <scanvdb/core/Memory.h>

#include <scanvdb/core/Error.h>

#include <algorithm>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace scanvdb::core {

std::uint64_t memoryLimitBytes() {
    std::uint64_t limit = UINT64_MAX;
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && pageSize > 0)
        limit = std::uint64_t(pages) * std::uint64_t(pageSize);
    for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
        struct rlimit rl;
        if (::getrlimit(resource, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY)
            limit = std::min<std::uint64_t>(limit, rl.rlim_cur);
    }
    return limit;
}

std::string formatBytes(double bytes) {
    char buf[48];
    if (bytes >= 1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0)
        std::snprintf(buf, sizeof(buf), "%.3g PiB",
                      bytes / (1024.0 * 1024.0 * 1024.0 * 1024.0 * 1024.0));
    else if (bytes >= 1024.0 * 1024.0 * 1024.0 * 1024.0)
        std::snprintf(buf, sizeof(buf), "%.1f TiB", bytes / (1024.0 * 1024.0 * 1024.0 * 1024.0));
    else if (bytes >= 1024.0 * 1024.0 * 1024.0)
        std::snprintf(buf, sizeof(buf), "%.1f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
    else
        std::snprintf(buf, sizeof(buf), "%.1f MiB", bytes / (1024.0 * 1024.0));
    return buf;
}

void requireMemory(double bytes, const std::string& what, const std::string& subject,
                   const std::string& parameter) {
    const std::uint64_t limit = memoryLimitBytes();
    if (!(bytes > double(limit)))
        return;
    const std::string msg = what + " needs " + formatBytes(bytes) + ", more than the " +
                            formatBytes(double(limit)) +
                            " this machine allows (physical memory or ulimit)";
    if (parameter.empty())
        throw Error(subject, msg);
    if (subject.empty())
        throw ParameterError(parameter, msg);
    throw ParameterError(parameter, msg, subject);
}

} // namespace scanvdb::core
