#pragma once

/// @file VolumeSource.h
/// @brief The one interface every scan reader implements: a volume delivered slice by slice.
///
/// Readers know file formats; they do not know grids. They hand out slabs of whole slices so
/// that conversion can stream: peak memory stays at the output grid plus a few slices, never
/// the dense volume. A new format (DICOM, NRRD, NIfTI) is one more class behind this interface
/// and one more branch in openSource() (SourceFactory.h).
///
/// Geometry contract, shared by every reader: index (i, j, k) = (column, row, slice), i varies
/// fastest in a slab. For images, j counts rows from the bottom, so an upright image stays
/// upright (row 0 of the image is j = ny - 1). Raw and .den volumes have no "top": their
/// second axis is j as stored. Scanner formats (DICOM, NIfTI) store j as the file stores
/// rows and say where every voxel lies through VolumeInfo::indexToWorld instead.

#include <scanvdb/io/Geometry.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <scanvdb/core/NameTable.h>
#include <string>

namespace scanvdb::io {

/// The numeric type a scan's samples are stored in.
enum class SampleType { UInt8, UInt16, Int16, UInt32, Half, Float };

inline constexpr core::NameTable<SampleType, 6> kSampleTypeNames{"type",
                                                                 "sample type",
                                                                 {{{SampleType::UInt8, "u8"},
                                                                   {SampleType::UInt16, "u16"},
                                                                   {SampleType::Int16, "i16"},
                                                                   {SampleType::UInt32, "u32"},
                                                                   {SampleType::Half, "f16"},
                                                                   {SampleType::Float, "f32"}}}};
/// True for integer types, whose samples map to [0,1] by the type's maximum by default.
bool isIntegerType(SampleType type);
/// The type's largest value (255, 65535, 32767, ...); 1 for floating point types.
double typeMaximum(SampleType type);

struct VolumeInfo {
    int nx = 0, ny = 0, nz = 0;
    SampleType type = SampleType::UInt8;
    std::string format;      ///< "mosaic", "stack", "raw", "den", "dicom", "nifti"
    std::string description; ///< human-readable layout, e.g. "10x9 tiles of 128x128"

    /// The scan's own index-to-world map in LPS millimetres (Geometry.h); empty for formats
    /// without patient geometry, whose spacing and origin the caller supplies.
    std::optional<Affine> indexToWorld;
    /// True when readSlices() delivers physical values (Hounsfield units, or a rescale the
    /// file prescribes, already applied): they are kept as they are, not mapped to [0,1].
    bool physicalValues = false;
    std::string valueUnit;     ///< e.g. "HU"; empty when the file names no unit
    double rescaleSlope = 1.0; ///< physical = stored * slope + intercept (applied)
    double rescaleIntercept = 0.0;

    /// Samples per voxel that readSlices() delivers: 1, or 3 for an image scan opened for its
    /// colour (ChannelChoice::Rgb).
    int channels = 1;

    std::size_t sliceVoxels() const { return std::size_t(nx) * std::size_t(ny); }
};

class VolumeSource {
public:
    virtual ~VolumeSource() = default;

    virtual const VolumeInfo& info() const = 0;
    /// The file (or directory) the samples come from, for error messages and metadata.
    virtual const std::string& path() const = 0;

    /// Reads slices [k0, k0 + count) as their stored numeric values (no normalisation), into
    /// @a out, which holds count * channels * nx * ny floats laid out i fastest, then j, then
    /// channel (a plane each), then slice.
    /// Slices are requested in increasing order; readers may rely on that to stream.
    /// Throws scanvdb::Error naming the file (and slice) on a read failure.
    virtual void readSlices(int k0, int count, float* out) = 0;

    /// Reads slices as readSlices() does, as bytes: for a source of 8-bit samples
    /// (info().type is UInt8) that delivers them as stored (not luma, which has fractions),
    /// at a quarter of the memory of floats. The default reads floats one slice at a time and
    /// narrows them; a reader that decodes bytes anyway overrides it to skip the floats.
    /// Throws std::logic_error when info().type is not UInt8 or a sample is not a whole number
    /// 0-255, scanvdb::Error as readSlices() does.
    virtual void readByteSlices(int k0, int count, std::uint8_t* out);

    /// True when readSlices() may run concurrently for disjoint slices (a stack: one file per
    /// slice, so decoding parallelises); false for sources read front to back.
    virtual bool concurrentSlices() const { return false; }
};

} // namespace scanvdb::io
