#pragma once

/// @file RawReader.h
/// @brief Raw volumes (headerless or with a fixed header), and VolPack .den files on top.

#include <scanvdb/core/NameTable.h>
#include <scanvdb/io/VolumeSource.h>

#include <fstream>
#include <string>
#include <vector>

namespace scanvdb::io {

enum class Endian { Little, Big };
inline constexpr core::NameTable<Endian, 2> kEndianNames{
    "endian", "byte order", {{{Endian::Little, "little"}, {Endian::Big, "big"}}}};

struct RawLayout {
    int nx = 0, ny = 0, nz = 0;
    SampleType type = SampleType::UInt8; ///< u8, u16, i16 or f32
    Endian endian = Endian::Little;
    std::size_t headerBytes = 0;
};

/// The sample types a raw volume may hold: u8, u16, i16 and f32.
bool isRawType(SampleType type);

class RawReader : public VolumeSource {
public:
    /// Throws scanvdb::Error naming the file when its size is not the header plus
    /// nx * ny * nz samples.
    RawReader(const std::string& path, const RawLayout& layout, std::string format = "raw");

    const VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }

    void readSlices(int k0, int count, float* out) override;

private:
    std::string mPath;
    RawLayout mLayout;
    VolumeInfo mInfo;
    std::ifstream mFile;
    std::vector<char> mBytes;
};

/// Reads a VolPack .den header (29 int16 then an int32 voxel count, 62 bytes; either byte
/// order, told by the version field) into a RawLayout of 8-bit samples. Throws scanvdb::Error
/// when the file is not a density file or its header is inconsistent.
RawLayout readDenHeader(const std::string& path);

} // namespace scanvdb::io
