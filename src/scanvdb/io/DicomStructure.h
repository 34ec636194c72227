#pragma once

/// @file DicomStructure.h
/// @brief A bounds check of a DICOM file's element structure, run before GDCM sees the file.
///
/// Debian's GDCM is built with assertions: a file cut inside its header aborts the process,
/// and one cut inside uncompressed pixel data decodes "successfully" with missing bytes. This
/// walk reads only tags and lengths (explicit and implicit VR, either byte order, undefined
/// lengths, sequences and encapsulated fragments) and checks that every element lies within
/// the file, so that a truncated or damaged file becomes one clear error instead.

#include <cstdint>
#include <string>

namespace scanvdb::io {

struct DicomStructure {
    bool hasPixelData = false; ///< a top-level (7FE0,0010) element
    /// Its length in bytes when it is stored uncompressed (defined length), else 0.
    std::uint64_t pixelBytes = 0;
    /// Encapsulated (compressed) pixel data: its items, the basic offset table included.
    int pixelItems = 0;
    bool encapsulated = false;
    std::string transferSyntax;
};

/// Walks @a path (a file with the DICM mark). Throws scanvdb::Error naming the file and the
/// element that runs past its end, or that cannot be parsed.
DicomStructure checkDicomStructure(const std::string& path);

} // namespace scanvdb::io
