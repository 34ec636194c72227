#pragma once

/// @file CheckedFile.h
/// @brief A file written through checked system calls: every write, seek, flush, fsync and
/// close is tested, and the first failure is kept and reported.
///
/// Libraries that write through their own streams (std::ofstream, stdio) may drop a failed
/// write on the floor: a full disk then yields a short file and a successful exit. Writers
/// hand such libraries stream() (or wrap write()/pwrite() in the library's I/O interface), so
/// that the bytes reach the disk through calls whose results are seen.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>

namespace scanvdb::core {

class CheckedFile {
public:
    /// Opens @a path for reading and writing, truncated; @a name is the file errors name (the
    /// target, not the temporary). Throws scanvdb::Error when it cannot be opened.
    CheckedFile(const std::filesystem::path& path, const std::string& name);
    /// Closes the descriptor without reporting; call finish() to learn whether all went well.
    ~CheckedFile();
    CheckedFile(const CheckedFile&) = delete;
    CheckedFile& operator=(const CheckedFile&) = delete;

    /// Writes all @a size bytes at the current position (retrying short writes and EINTR).
    /// Throws scanvdb::Error on failure, and remembers it.
    void write(const void* data, std::size_t size);
    /// Writes at @a offset without moving the position.
    void pwrite(const void* data, std::size_t size, std::int64_t offset);
    /// Reads up to @a size bytes at @a offset (some libraries read back what they wrote).
    std::size_t pread(void* data, std::size_t size, std::int64_t offset);
    void seek(std::int64_t offset);
    std::int64_t tell();
    std::int64_t size();

    /// A buffered, seekable std::ostream over the file; its failures throw (badbit is in its
    /// exception mask) and are remembered. Created on first use.
    std::ostream& stream();

    /// Flushes stream(), fsyncs and closes. Throws scanvdb::Error naming the file when this or
    /// any earlier operation failed (e.g. "No space left on device").
    void finish();

    /// Records a failure found by a caller (a library's own error state) so finish() throws.
    void fail(const std::string& what);
    bool failed() const { return !mError.empty(); }
    /// The first failure, in the system's words; empty when none.
    const std::string& error() const { return mError; }
    const std::string& name() const { return mName; }

private:
    [[noreturn]] void raise(const std::string& what);
    class Buffer;

    std::string mName;
    int mFd = -1;
    std::string mError;
    std::unique_ptr<Buffer> mBuffer;
    std::unique_ptr<std::ostream> mStream;
};

} // namespace scanvdb::core
