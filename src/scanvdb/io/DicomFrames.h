#pragma once

/// @file DicomFrames.h
/// @brief The frames of an enhanced (multi-frame) DICOM image and the decoding of DICOM pixel
/// data, through GDCM.
///
/// An enhanced image (Enhanced CT or MR Image Storage) holds every slice of a stack in one
/// file. Where a classic slice carries its position, orientation, pixel spacing and rescale at
/// the top level, an enhanced one carries them per frame, in functional groups: each item of
/// the Per-frame Functional Groups Sequence (5200,9230) describes one frame, and what all
/// frames share sits once in the Shared Functional Groups Sequence (5200,9229). The groups
/// read here are Plane Position (0020,9113), Plane Orientation (0020,9116), Pixel Measures
/// (0028,9110) and Pixel Value Transformation (0028,9145); a frame takes each from its own
/// item, else from the shared item, else from the top level of the file.

#include <scanvdb/io/DicomStructure.h>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace scanvdb::io {

/// What one frame of an enhanced image says of its place and values.
struct DicomFrameGeometry {
    bool hasPosition = false, hasOrientation = false, hasSpacing = false;
    std::array<double, 3> position{};
    std::array<double, 6> orientation{};
    std::array<double, 2> pixelSpacing{1.0, 1.0}; ///< DICOM order: between rows, between columns
    double slope = 1.0, intercept = 0.0, thickness = 0.0, sliceSpacing = 0.0;
};

/// The functional groups of @a file, a multi-frame image of @a frames frames (its Number of
/// Frames) of @a frameBytes bytes each when uncompressed, in the order the frames are stored;
/// @a structure is the file's checkDicomStructure(). Only the header is read, not the pixel
/// data. Throws scanvdb::Error naming the file when the Per-frame Functional Groups Sequence
/// is missing or holds another number of items than @a frames, or when the pixel data holds
/// fewer frames than @a frames (fewer bytes, or fewer compressed fragments). A frame without
/// a position or orientation comes back with hasPosition / hasOrientation false.
std::vector<DicomFrameGeometry> readDicomFrames(const std::string& file, int frames,
                                                std::size_t frameBytes,
                                                const DicomStructure& structure);

/// The backslash-separated numbers of a DICOM decimal or integer string; empty when any of
/// them is not a finite number.
std::vector<double> parseDicomNumbers(const std::string& text);

/// A DICOM file's pixel data, decoded (GDCM: uncompressed, RLE, JPEG, JPEG-LS, JPEG 2000).
struct DecodedPixels {
    std::vector<char> raw;
    int scalarType = 0; ///< gdcm::PixelFormat::ScalarType
    std::size_t pixelSize = 0;
};

/// Decodes @a file, which must hold @a frames frames of @a columns x @a rows grey samples.
/// Throws scanvdb::Error naming the file otherwise, or when it cannot be decoded.
DecodedPixels decodeDicomPixels(const std::string& file, int columns, int rows, int frames);

/// Frame @a frame of @a pixels as physical values (stored * slope + intercept) into @a out
/// (columns x rows floats). Throws scanvdb::Error naming @a file for an unsupported type.
void convertFrame(const DecodedPixels& pixels, const std::string& file, std::size_t frameVoxels,
                  int frame, double slope, double intercept, float* out);

} // namespace scanvdb::io
