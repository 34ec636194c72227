#pragma once

/// @file FuzzSupport.h
/// @brief What the fuzz targets share: the fuzzed bytes as a file, and reading a source the
/// way `scanvdb convert` does.
///
/// A target passes when the reader returns or throws scanvdb::Error: any other exception
/// escapes to libFuzzer, which reports it as a crash, as it does signals, sanitizer reports,
/// timeouts and allocations over its -rss_limit_mb.

#include <scanvdb/io/VolumeSource.h>

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace scanvdb::fuzz {

/// A scratch directory of this process, removed at exit.
inline const std::filesystem::path& scratchDir() {
    static const struct Dir {
        std::filesystem::path path;
        Dir() {
            path = std::filesystem::temp_directory_path() /
                   ("scanvdb-fuzz-" + std::to_string(::getpid()));
            std::filesystem::create_directories(path);
        }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    } dir;
    return dir.path;
}

/// Writes @a size bytes to scratchDir()/@a name and returns its path.
inline std::string writeScratch(const std::string& name, const std::uint8_t* data,
                                std::size_t size) {
    const std::filesystem::path p = scratchDir() / name;
    std::FILE* f = std::fopen(p.c_str(), "wb");
    if (!f)
        std::abort();
    if (size && std::fwrite(data, 1, size, f) != size)
        std::abort();
    std::fclose(f);
    return p.string();
}

/// Writes @a size bytes gzip-compressed to scratchDir()/@a name and returns its path.
inline std::string writeScratchGzip(const std::string& name, const std::uint8_t* data,
                                    std::size_t size) {
    const std::filesystem::path p = scratchDir() / name;
    gzFile f = gzopen(p.c_str(), "wb");
    if (!f)
        std::abort();
    if (size && gzwrite(f, data, unsigned(size)) != int(size))
        std::abort();
    gzclose(f);
    return p.string();
}

/// Where the input of a target that makes several files separates one file from the next.
inline const std::string kNextFile = "\n#next-file#\n";

/// The parts of @a size bytes at @a data between kNextFile marks (at most @a most: the last
/// part keeps the rest).
inline std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size,
                                           std::size_t most) {
    const std::string all(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> parts;
    std::size_t begin = 0;
    while (parts.size() + 1 < most) {
        const std::size_t end = all.find(kNextFile, begin);
        if (end == std::string::npos)
            break;
        parts.push_back(all.substr(begin, end - begin));
        begin = end + kNextFile.size();
    }
    parts.push_back(all.substr(begin));
    return parts;
}

/// Volumes larger than this are not read: sizing outputs against memory is the converter's
/// job (its own checks), not the readers' under test here.
constexpr std::size_t kMaxSamples = std::size_t(1) << 22;

/// Reads every slice of @a source, one at a time, as the converter does.
inline void readAll(io::VolumeSource& source) {
    const io::VolumeInfo& info = source.info();
    if (info.nx <= 0 || info.ny <= 0 || info.nz <= 0)
        std::abort();                                            // readers must refuse these
    if (info.sliceVoxels() > kMaxSamples / std::size_t(info.nz)) // no overflow
        return;
    std::vector<float> slice(info.sliceVoxels());
    for (int k = 0; k < info.nz; ++k)
        source.readSlices(k, 1, slice.data());
}

} // namespace scanvdb::fuzz
