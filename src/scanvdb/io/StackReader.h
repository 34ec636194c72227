#pragma once

/// @file StackReader.h
/// @brief A slice stack: one image per slice, in natural sort order (s2 before s10).

#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/VolumeSource.h>

#include <string>
#include <vector>

namespace scanvdb::io {

/// Natural order: runs of digits compare by value, the rest byte-wise ("s2" < "s10").
bool naturalLess(const std::string& a, const std::string& b);

/// The slice files of a stack: the image files of a directory (by the extensions OIIO knows,
/// hidden files skipped), or the given files, in natural order. Throws scanvdb::Error when
/// none are found.
std::vector<std::string> listStackFiles(const std::vector<std::string>& inputs);

class StackReader : public VolumeSource {
public:
    /// Opens every slice's header up front so that a slice of another size or type is
    /// reported before any work is done.
    StackReader(const std::vector<std::string>& files, ChannelChoice channel);

    const VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }
    const std::vector<std::string>& files() const { return mFiles; }

    /// Thread-safe for disjoint slices: every call opens its own files.
    void readSlices(int k0, int count, float* out) override;
    /// Decodes straight to bytes (ImageFile::readRows()), no floats on the way.
    void readByteSlices(int k0, int count, std::uint8_t* out) override;
    bool concurrentSlices() const override { return true; }

private:
    std::vector<std::string> mFiles;
    ChannelChoice mChannel;
    std::string mPath;
    VolumeInfo mInfo;
};

} // namespace scanvdb::io
