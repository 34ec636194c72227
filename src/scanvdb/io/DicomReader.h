#pragma once

/// @file DicomReader.h
/// @brief DICOM series (a folder of slice files, any names) as a VolumeSource, through GDCM.
///
/// Files are recognised by content (the "DICM" mark after the 128-byte preamble), never by
/// name; other files are ignored and counted. Slices are grouped by SeriesInstanceUID and
/// ordered by their position along the slice normal (the cross product of the two direction
/// cosines), not by file name or instance number. The index-to-world map is the series' own:
/// i along the rows' direction cosine, j down the columns, k from the first to the last slice
/// position, so a gantry tilt becomes a sheared map rather than a resampled volume.
///
/// A series whose slices disagree (size, orientation, pixel spacing), that repeats a position,
/// whose spacing is uneven or that misses slices is refused with the file at fault; missing
/// slices can instead be filled with the smallest value of the slices beside each gap
/// (allowGaps), which the grid then holds as background. Values are the
/// stored samples with each file's rescale slope and intercept applied (Hounsfield units for
/// CT). Compressed transfer syntaxes (RLE, JPEG, JPEG-LS, JPEG 2000) decode through GDCM.
///
/// A multi-frame (enhanced) image holds many slices in one file: each frame becomes one slice
/// entry with the position, orientation, spacing and rescale of its functional groups
/// (DicomFrames.h), and frames are ordered and checked exactly as the files of a series are.

#include <scanvdb/io/DicomFrames.h>
#include <scanvdb/io/VolumeSource.h>

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace scanvdb::io {

/// True when @a path is a regular file with the DICOM mark at byte 128.
bool isDicomFile(const std::string& path);
/// True when @a dir (searched recursively) holds at least one DICOM file.
bool holdsDicom(const std::string& dir);

/// One series of a folder, as listed for the user.
struct DicomSeriesSummary {
    std::string uid, modality, description;
    int columns = 0, rows = 0, slices = 0; ///< slices: the files of the series
    std::array<double, 3> spacing{};       ///< i, j (pixel spacing), k (between the first two)
    std::string firstFile;
};

struct DicomSeriesList {
    std::vector<DicomSeriesSummary> series; ///< most slices first
    int ignoredFiles = 0;                   ///< files that are not DICOM images
    std::string firstIgnored;
};

/// Lists the series under @a path (a folder, searched recursively, or one file).
/// Throws scanvdb::Error naming @a path when it holds no DICOM image.
DicomSeriesList listDicomSeries(const std::string& path);

struct DicomOptions {
    /// The series' UID, or its 1-based place in listDicomSeries()'s order; empty: the first
    /// (the one with the most files).
    std::string series;
    /// Fill missing slices (with the smallest value beside the gap) instead of refusing.
    bool allowGaps = false;
};

class DicomReader : public VolumeSource {
public:
    /// Scans, groups and orders the series. Throws scanvdb::Error naming the file at fault.
    DicomReader(const std::string& path, const DicomOptions& options);

    const VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }
    void readSlices(int k0, int count, float* out) override;
    /// One file per slice: slices decode in parallel.
    bool concurrentSlices() const override { return true; }

    /// What the reader decided that the user should hear: the series picked among several,
    /// files ignored, slices filled, a gantry tilt. One line each.
    const std::vector<std::string>& notes() const { return mNotes; }
    const std::string& seriesUid() const { return mUid; }
    /// The file of slice k; empty for a filled gap.
    const std::string& sliceFile(int k) const { return mSlices[std::size_t(k)].file; }

private:
    struct Slice {
        std::string file; ///< empty: a missing slice, filled
        int frame = -1;   ///< the frame of a multi-frame file; -1: a single-frame file
        int frames = 1;   ///< the frames of the file
        double slope = 1.0, intercept = 0.0;
    };
    void readOne(int k, float* out) const;

    std::string mPath, mUid;
    VolumeInfo mInfo;
    std::vector<Slice> mSlices;
    std::vector<std::string> mNotes;
    float mFill = 0.f; ///< value of filled slices
    /// Multi-frame files: the decoded pixel data of those being read, and the last slice
    /// each file holds.
    mutable std::mutex mDecodedMutex;
    mutable std::map<std::string, std::shared_ptr<const DecodedPixels>> mDecoded;
    std::map<std::string, int> mLastSliceOfFile;
};

} // namespace scanvdb::io
