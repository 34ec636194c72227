#include <scanvdb/core/MappedFile.h>

#include <scanvdb/core/Error.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

namespace scanvdb::core {

MappedFile::MappedFile(const std::filesystem::path& path) {
    const std::string name = path.string();
    mFd = ::open(name.c_str(), O_RDONLY);
    if (mFd < 0)
        throw Error(name, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(mFd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(mFd); // the destructor does not run for a throwing constructor
        throw Error(name, "is not a regular file");
    }
    mSize = std::size_t(st.st_size);
    if (mSize == 0)
        return;
    void* p = ::mmap(nullptr, mSize, PROT_READ, MAP_SHARED, mFd, 0);
    if (p == MAP_FAILED) {
        const int error = errno;
        ::close(mFd);
        throw Error(name, std::string("cannot map: ") + std::strerror(error));
    }
    mData = static_cast<unsigned char*>(p);
}

MappedFile::~MappedFile() {
    if (mData)
        ::munmap(mData, mSize);
    if (mFd >= 0)
        ::close(mFd);
}

void MappedFile::release(std::size_t from, std::size_t to) const {
    const std::size_t page = std::size_t(::sysconf(_SC_PAGESIZE));
    from = (from + page - 1) / page * page;
    to = std::min(to, mSize) / page * page;
    if (mData && to > from)
        ::madvise(mData + from, to - from, MADV_DONTNEED);
}

std::size_t releaseMappedPages(const std::filesystem::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        return 0;
    std::ifstream maps("/proc/self/maps");
    std::size_t released = 0;
    std::string line;
    // start-end perms offset major:minor inode [path]
    while (std::getline(maps, line)) {
        unsigned long start = 0, end = 0, offset = 0, inode = 0;
        unsigned major = 0, minor = 0;
        char perms[8] = {};
        if (std::sscanf(line.c_str(), "%lx-%lx %7s %lx %x:%x %lu", &start, &end, perms, &offset,
                        &major, &minor, &inode) != 7)
            continue;
        if (inode != st.st_ino || makedev(major, minor) != st.st_dev || perms[1] == 'w' ||
            end <= start)
            continue;
        // Read-only: the pages are the file's own, never this process's changes to them.
        if (::madvise(reinterpret_cast<void*>(start), end - start, MADV_DONTNEED) == 0)
            released += end - start;
    }
    return released;
}

} // namespace scanvdb::core
