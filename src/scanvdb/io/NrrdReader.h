#pragma once

/// @file NrrdReader.h
/// @brief 3D NRRD volumes (.nrrd, .nhdr) as a VolumeSource: the header through Teem, the
/// samples streamed slice by slice.
///
/// Teem parses the header (space, space directions, space origin, per-axis spacing, type,
/// encoding, byte order, detached data files) and leaves the data file open at its first
/// sample; slices are then read from there (raw) or through zlib (gzip), so peak memory stays
/// at a few slices like every other reader; Teem itself would load the whole volume.
/// Geometry: the space directions and origin in the header's space (LPS, RAS or LAS, turned
/// into LPS); without a space, the axis spacings. Values as stored.

#include <scanvdb/io/VolumeSource.h>

#include <memory>
#include <string>

namespace scanvdb::io {

/// True for names ending in .nrrd or .nhdr (any case).
bool isNrrdName(const std::string& path);

class NrrdReader : public VolumeSource {
public:
    /// Throws scanvdb::Error naming the file.
    explicit NrrdReader(const std::string& path);
    ~NrrdReader() override;

    const VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }
    void readSlices(int k0, int count, float* out) override;

private:
    struct Impl;
    std::string mPath;
    VolumeInfo mInfo;
    std::unique_ptr<Impl> mImpl;
};

} // namespace scanvdb::io
