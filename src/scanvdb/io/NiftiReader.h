#pragma once

/// @file NiftiReader.h
/// @brief NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz, .hdr/.img) as a VolumeSource, through
/// niftilib.
///
/// Geometry: the sform when its code is set, else the qform, else the voxel sizes alone (an
/// Analyze-style file); NIfTI's world is RAS and is delivered here in LPS like every reader
/// (x and y negated). A negative determinant (radiological storage) stays in the map: the
/// anatomy lands where the file says, nothing is flipped or resampled. Values are as stored,
/// through scl_slope/scl_inter when the file sets them. A 4D file needs the volume to read.
/// The header's claim is checked against the file before anything is allocated: the data
/// must fit in the file (for gzip, in the uncompressed size its trailer records).

#include <scanvdb/io/VolumeSource.h>

#include <cstdint>
#include <memory>
#include <string>

namespace scanvdb::io {

/// True for names ending in .nii, .nii.gz, .hdr, .hdr.gz (any case).
bool isNiftiName(const std::string& path);

class NiftiReader : public VolumeSource {
public:
    /// @param volume the time point of a 4D file; -1: the file must be 3D.
    /// Throws scanvdb::Error naming the file, ParameterError("volume", ...) for a 4D file
    /// without a volume or a volume out of range.
    NiftiReader(const std::string& path, int volume);
    ~NiftiReader() override;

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
