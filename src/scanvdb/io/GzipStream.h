#pragma once

/// @file GzipStream.h
/// @brief gzip data read front to back and verified: the stream the NRRD and NIfTI readers share.
///
/// A gzip stream proves its data only at its end: the trailer holds the CRC-32 and the length
/// of everything before it. A reader that stops once it has the voxels it needs never sees
/// that proof, and a flipped bit inside a stored (or luckily still decodable) block becomes a
/// wrong voxel without a word. zlib's gzread() is no help at the end either: a stream cut off
/// just before its trailer, where a read happened to stop, reads as complete. This class runs
/// zlib's inflate itself, so that it knows whether a member ended at its trailer.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace scanvdb::io {

class GzipStream {
public:
    /// Reads the gzip data that start at byte @a start of @a file (not owned: left open).
    /// @a path names the file in errors.
    GzipStream(std::FILE* file, int64_t start, std::string path);
    ~GzipStream();
    GzipStream(const GzipStream&) = delete;
    GzipStream& operator=(const GzipStream&) = delete;

    /// Decompresses up to @a bytes into @a out and returns how many it wrote: fewer only where
    /// the data end, or where the file ends inside them. Members of
    /// a concatenated stream are read as one; bytes after the last are ignored, as zlib does.
    /// Throws scanvdb::Error(path, "gzip data is damaged: <zlib's message>") on damage,
    /// a wrong CRC-32 or length among it.
    std::size_t read(void* out, std::size_t bytes);
    /// Decompresses and drops @a bytes (fewer where the data end); returns how many.
    uint64_t skip(uint64_t bytes);
    /// Back to the first byte of the data.
    void rewind();
    /// Reads on to the end of the data, so that every member's trailer is checked. Throws as
    /// read() does, and "gzip data is damaged: unexpected end of file" when the file ends
    /// before the last trailer.
    void verifyToEnd();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// True when byte @a start of @a file begins a gzip member (its magic, 1f 8b); the file's
/// position is left unspecified.
bool startsGzip(std::FILE* file, int64_t start);

} // namespace scanvdb::io
