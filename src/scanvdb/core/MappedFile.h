#pragma once

/// @file MappedFile.h
/// @brief A whole regular file mapped read-only: the bytes that the .vdb checks walk and the
/// checksum covers, read once without copying.

#include <cstddef>
#include <filesystem>

namespace scanvdb::core {

/// @warning The mapping reflects later writes to the file (MAP_SHARED): map a file nobody else
/// writes while it is held.
class MappedFile {
public:
    /// Throws scanvdb::Error(path, ...) when the file cannot be opened, is not a regular file
    /// or cannot be mapped. An empty file maps to no bytes (data() is null).
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    unsigned char* data() const { return mData; }
    std::size_t size() const { return mSize; }
    /// Lets go of the whole pages within bytes [@a from, @a to): they leave this process's
    /// resident set and stay in the page cache, and a later read faults them back in.
    void release(std::size_t from, std::size_t to) const;

private:
    int mFd = -1;
    unsigned char* mData = nullptr;
    std::size_t mSize = 0;
};

/// Lets go of this process's resident pages of every read-only mapping of the file at @a path,
/// whoever made it (OpenVDB's delayed loading maps a .vdb and decodes leaves from there), as
/// MappedFile::release() does for its own: the pages stay in the page cache, and a later read
/// through the mapping faults them back in with the same bytes. The mappings are found in
/// /proc/self/maps by the file's device and inode. Returns the bytes of mapping it went over
/// (0 when the file or /proc cannot be read: nothing is released, nothing fails).
/// @warning Safe while other threads read the mappings (they fault the pages back in); the
/// file must not be written meanwhile, as for any mapping of it.
std::size_t releaseMappedPages(const std::filesystem::path& path);

} // namespace scanvdb::core
