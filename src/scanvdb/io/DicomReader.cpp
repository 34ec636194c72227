#include <scanvdb/io/DicomReader.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/io/DicomFrames.h>
#include <scanvdb/io/DicomStructure.h>

#include <gdcmScanner.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

namespace fs = std::filesystem;

namespace scanvdb::io {

namespace {

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kModality(0x0008, 0x0060), kDescription(0x0008, 0x103e),
    kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kRows(0x0028, 0x0010),
    kColumns(0x0028, 0x0011), kPixelSpacing(0x0028, 0x0030), kSlope(0x0028, 0x1053),
    kIntercept(0x0028, 0x1052), kFrames(0x0028, 0x0008), kSamplesPerPixel(0x0028, 0x0002),
    kBitsAllocated(0x0028, 0x0100), kPixelRepresentation(0x0028, 0x0103),
    kThickness(0x0018, 0x0050), kSliceSpacing(0x0018, 0x0088), kPixelData(0x7fe0, 0x0010);

/// GDCM reports through its own global streams; scanvdb reports each problem once, itself.
void silenceGdcm() {
    static std::once_flag once;
    std::call_once(once, [] {
        gdcm::Trace::SetDebug(false);
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
    });
}

std::string trim(const char* text) {
    if (!text)
        return {};
    std::string s(text);
    const auto notSpace = [](unsigned char c) { return c != ' ' && c != '\0'; };
    s.erase(std::find_if(s.rbegin(), s.rend(), notSpace).base(), s.end());
    s.erase(s.begin(), std::find_if(s.begin(), s.end(), notSpace));
    return s;
}

/// A DICOM decimal/integer string with backslash-separated values; empty on any bad value.
std::vector<double> parseNumbers(const char* text) {
    return text ? parseDicomNumbers(text) : std::vector<double>{};
}

double numberOr(const char* text, double fallback) {
    const auto v = parseNumbers(text);
    return v.size() == 1 ? v[0] : fallback;
}

/// What the scanner learnt of one file, or of one frame of a multi-frame file.
struct FileEntry {
    std::string file, uid, modality, description;
    int frame = -1; ///< the frame of a multi-frame file (in storage order); -1: the whole file
    int rows = 0, columns = 0, frames = 1, samples = 1, bits = 16, representation = 0;
    bool hasPosition = false, hasOrientation = false, hasSpacing = false;
    std::array<double, 3> position{};
    std::array<double, 6> orientation{};
    std::array<double, 2> pixelSpacing{1.0, 1.0}; ///< DICOM order: between rows, between columns
    double slope = 1.0, intercept = 0.0, thickness = 0.0, sliceSpacing = 0.0;

    std::array<double, 3> normal() const {
        const double* r = orientation.data();
        const double* c = orientation.data() + 3;
        return {r[1] * c[2] - r[2] * c[1], r[2] * c[0] - r[0] * c[2], r[0] * c[1] - r[1] * c[0]};
    }
    double along(const std::array<double, 3>& n) const {
        return n[0] * position[0] + n[1] * position[1] + n[2] * position[2];
    }
    /// The file, and the frame (counted from 1, as DICOM does) of a multi-frame file.
    std::string where() const {
        return frame < 0 ? file : file + " (frame " + std::to_string(frame + 1) + ")";
    }
};

/// One entry per frame of the multi-frame file @a e, with each frame's geometry and rescale.
void addFrames(const FileEntry& e, const DicomStructure& structure, std::vector<FileEntry>& out) {
    if (e.samples != 1)
        throw Error(e.file, "holds " + std::to_string(e.samples) +
                                " samples per pixel; only grey-scale images are volumes");
    if (e.bits != 8 && e.bits != 16 && e.bits != 32)
        throw Error(e.file, "has " + std::to_string(e.bits) + " bits per sample");
    const std::size_t frameBytes =
        std::size_t(e.rows) * std::size_t(e.columns) * std::size_t(e.bits / 8);
    const auto frames = readDicomFrames(e.file, e.frames, frameBytes, structure);
    for (std::size_t f = 0; f < frames.size(); ++f) {
        const DicomFrameGeometry& g = frames[f];
        FileEntry x = e;
        x.frame = int(f);
        x.hasPosition = g.hasPosition;
        x.hasOrientation = g.hasOrientation;
        x.hasSpacing = g.hasSpacing;
        x.position = g.position;
        x.orientation = g.orientation;
        x.pixelSpacing = g.pixelSpacing;
        x.slope = g.slope;
        x.intercept = g.intercept;
        x.thickness = g.thickness;
        x.sliceSpacing = g.sliceSpacing;
        out.push_back(std::move(x));
    }
}

struct Scan {
    std::map<std::string, std::vector<FileEntry>> series; ///< by UID
    int ignored = 0;
    std::string firstIgnored;
};

void ignore(Scan& scan, const std::string& file) {
    if (scan.ignored++ == 0)
        scan.firstIgnored = file;
}

Scan scanPath(const std::string& path) {
    silenceGdcm();
    Scan scan;
    std::vector<std::string> files;
    if (fs::is_directory(path)) {
        std::error_code ec;
        for (fs::recursive_directory_iterator it(path, ec), end; !ec && it != end;
             it.increment(ec)) {
            if (!it->is_regular_file(ec))
                continue;
            const std::string f = it->path().string();
            if (isDicomFile(f))
                files.push_back(f);
            else
                ignore(scan, f);
        }
        if (ec)
            throw Error(path, "cannot list the folder: " + ec.message());
        std::sort(files.begin(), files.end());
    } else if (isDicomFile(path)) {
        files.push_back(path);
    }
    if (files.empty())
        throw Error(path, "holds no DICOM file");

    // GDCM aborts on some damaged headers: every file is bounds-checked first.
    std::vector<std::string> images;
    std::map<std::string, DicomStructure> structures;
    for (const std::string& f : files) {
        DicomStructure structure = checkDicomStructure(f);
        if (structure.hasPixelData)
            images.push_back(f), structures[f] = std::move(structure);
        else if (files.size() == 1)
            throw Error(f, "holds no pixel data");
        else
            ignore(scan, f);
    }
    files.swap(images);
    if (files.empty())
        throw Error(path, "holds no DICOM image");

    gdcm::Scanner scanner;
    for (const gdcm::Tag& t :
         {kSeriesUid, kModality, kDescription, kPosition, kOrientation, kRows, kColumns,
          kPixelSpacing, kSlope, kIntercept, kFrames, kSamplesPerPixel, kBitsAllocated,
          kPixelRepresentation, kThickness, kSliceSpacing})
        scanner.AddTag(t);
    gdcm::Directory::FilenamesType names(files.begin(), files.end());
    scanner.Scan(names);
    for (const std::string& f : files) {
        if (!scanner.IsKey(f.c_str()))
            throw Error(f,
                        "is marked as DICOM but its header cannot be read (truncated or damaged)");
        auto value = [&](const gdcm::Tag& t) { return scanner.GetValue(f.c_str(), t); };
        FileEntry e;
        e.file = f;
        e.uid = trim(value(kSeriesUid));
        e.rows = int(numberOr(value(kRows), 0));
        e.columns = int(numberOr(value(kColumns), 0));
        if (e.uid.empty() || e.rows <= 0 || e.columns <= 0) { // a DICOMDIR, a report, ...
            ignore(scan, f);
            continue;
        }
        e.modality = trim(value(kModality));
        e.description = trim(value(kDescription));
        e.frames = int(numberOr(value(kFrames), 1));
        e.samples = int(numberOr(value(kSamplesPerPixel), 1));
        e.bits = int(numberOr(value(kBitsAllocated), 16));
        e.representation = int(numberOr(value(kPixelRepresentation), 0));
        const auto pos = parseNumbers(value(kPosition));
        const auto ori = parseNumbers(value(kOrientation));
        const auto sp = parseNumbers(value(kPixelSpacing));
        if ((e.hasPosition = pos.size() == 3))
            std::copy(pos.begin(), pos.end(), e.position.begin());
        if ((e.hasOrientation = ori.size() == 6))
            std::copy(ori.begin(), ori.end(), e.orientation.begin());
        if ((e.hasSpacing = sp.size() == 2))
            std::copy(sp.begin(), sp.end(), e.pixelSpacing.begin());
        e.slope = numberOr(value(kSlope), 1.0);
        e.intercept = numberOr(value(kIntercept), 0.0);
        e.thickness = numberOr(value(kThickness), 0.0);
        e.sliceSpacing = numberOr(value(kSliceSpacing), 0.0);
        if (e.frames < 1)
            throw Error(f, "has " + std::to_string(e.frames) + " frames");
        if (e.frames > 1)
            addFrames(e, structures.at(f), scan.series[e.uid]);
        else
            scan.series[e.uid].push_back(std::move(e));
    }
    if (scan.series.empty())
        throw Error(path, "holds no DICOM image");
    return scan;
}

/// Series, most files first (then by UID, so that the order is the same on every run).
std::vector<const std::vector<FileEntry>*> orderedSeries(const Scan& scan) {
    std::vector<const std::vector<FileEntry>*> out;
    for (const auto& [uid, files] : scan.series)
        out.push_back(&files);
    std::stable_sort(out.begin(), out.end(),
                     [](auto* a, auto* b) { return a->size() > b->size(); });
    return out;
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
}

/// "N files", or for multi-frame files "N frames in M file(s)".
std::string countFiles(const std::vector<FileEntry>& entries) {
    std::vector<std::string> files;
    bool frames = false;
    for (const FileEntry& e : entries) {
        files.push_back(e.file);
        frames = frames || e.frame >= 0;
    }
    std::sort(files.begin(), files.end());
    const std::size_t n = std::size_t(std::unique(files.begin(), files.end()) - files.begin());
    return frames ? std::to_string(entries.size()) + " frames in " + std::to_string(n) + " file" +
                        (n == 1 ? "" : "s")
                  : std::to_string(n) + " files";
}

/// Files in order along the slice normal (only files with orientation and position).
std::vector<FileEntry> sortedAlongNormal(std::vector<FileEntry> files) {
    const auto n = files.front().normal();
    std::stable_sort(files.begin(), files.end(), [&](const FileEntry& a, const FileEntry& b) {
        return a.along(n) < b.along(n);
    });
    return files;
}

} // namespace

bool isDicomFile(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) < 132)
        return false;
    std::ifstream in(path, std::ios::binary);
    char mark[4] = {};
    in.seekg(128);
    in.read(mark, 4);
    return in && std::equal(mark, mark + 4, "DICM");
}

bool holdsDicom(const std::string& dir) {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec) && isDicomFile(it->path().string()))
            return true;
    return false;
}

DicomSeriesList listDicomSeries(const std::string& path) {
    const Scan scan = scanPath(path);
    DicomSeriesList list;
    list.ignoredFiles = scan.ignored;
    list.firstIgnored = scan.firstIgnored;
    for (const auto* files : orderedSeries(scan)) {
        const FileEntry& f = files->front();
        DicomSeriesSummary s;
        s.uid = f.uid;
        s.modality = f.modality;
        s.description = f.description;
        s.columns = f.columns;
        s.rows = f.rows;
        s.slices = int(files->size()); // a multi-frame file counts its frames
        s.spacing = {f.pixelSpacing[1], f.pixelSpacing[0], f.thickness};
        const bool geometry = std::all_of(files->begin(), files->end(), [](const FileEntry& e) {
            return e.hasPosition && e.hasOrientation;
        });
        if (geometry && files->size() > 1) {
            const auto sorted = sortedAlongNormal(*files);
            const auto n = sorted.front().normal();
            s.spacing[2] = sorted[1].along(n) - sorted[0].along(n);
        }
        s.firstFile = f.file;
        list.series.push_back(s);
    }
    return list;
}

DicomReader::DicomReader(const std::string& path, const DicomOptions& options) : mPath(path) {
    const Scan scan = scanPath(path);
    const auto series = orderedSeries(scan);
    const std::vector<FileEntry>* chosen = nullptr;
    int place = 0;
    if (options.series.empty()) {
        chosen = series.front();
        place = 1;
    } else {
        for (std::size_t s = 0; s < series.size(); ++s)
            if (series[s]->front().uid == options.series)
                chosen = series[s], place = int(s) + 1;
        if (!chosen) {
            const std::string& t = options.series;
            const bool digits =
                !t.empty() && t.size() < 6 &&
                std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
            const int n = digits ? std::stoi(t) : 0;
            if (n < 1 || n > int(series.size()))
                throw ParameterError("series",
                                     "no series '" + t + "' (" + std::to_string(series.size()) +
                                         " series, numbered from 1)",
                                     path);
            chosen = series[std::size_t(n - 1)];
            place = n;
        }
    }
    const FileEntry& first = chosen->front();
    mUid = first.uid;
    if (series.size() > 1)
        mNotes.push_back(path + ": " + std::to_string(series.size()) + " series; reading " +
                         std::to_string(place) +
                         (options.series.empty() ? ", the largest: " : ": ") + mUid + " (" +
                         first.modality + ", " + std::to_string(chosen->size()) + " files)");
    if (scan.ignored > 0)
        mNotes.push_back(path + ": ignored " + std::to_string(scan.ignored) +
                         " file(s) that are not DICOM images, e.g. " + scan.firstIgnored);

    // Every slice must agree with the first on what makes a regular volume.
    for (const FileEntry& f : *chosen) {
        if (f.samples != 1)
            throw Error(f.where(), "holds " + std::to_string(f.samples) +
                                       " samples per pixel; only "
                                       "grey-scale images are volumes");
        if (f.bits != 8 && f.bits != 16 && f.bits != 32)
            throw Error(f.where(), "has " + std::to_string(f.bits) + " bits per sample");
        if (!f.hasPosition || !f.hasOrientation)
            throw Error(f.where(), "has no image position or orientation (patient geometry)");
        if (f.rows != first.rows || f.columns != first.columns)
            throw Error(f.where(),
                        "is " + std::to_string(f.columns) + "x" + std::to_string(f.rows) +
                            ", other slices of the series are " + std::to_string(first.columns) +
                            "x" + std::to_string(first.rows));
        for (int a = 0; a < 6; ++a)
            if (std::abs(f.orientation[std::size_t(a)] - first.orientation[std::size_t(a)]) > 1e-4)
                throw Error(f.where(), "has another orientation than " + first.where());
        for (int a = 0; a < 2; ++a)
            if (std::abs(f.pixelSpacing[std::size_t(a)] - first.pixelSpacing[std::size_t(a)]) >
                1e-4 * first.pixelSpacing[std::size_t(a)])
                throw Error(f.where(), "has another pixel spacing than " + first.where());
    }
    if (!(first.pixelSpacing[0] > 0.0 && first.pixelSpacing[1] > 0.0))
        throw Error(first.file, "pixel spacing must be positive");
    const auto& o = first.orientation;
    const auto n = first.normal();
    const double nLen = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nLen > 0.5))
        throw Error(first.file, "image orientation has parallel or zero direction cosines");

    const std::vector<FileEntry> sorted = sortedAlongNormal(*chosen);
    const double minPixel = std::min(first.pixelSpacing[0], first.pixelSpacing[1]);
    std::vector<double> steps;
    for (std::size_t s = 1; s < sorted.size(); ++s) {
        const double d = sorted[s].along(n) - sorted[s - 1].along(n);
        if (d < 1e-2 * minPixel)
            throw Error(sorted[s].where(),
                        "repeats the slice position of " + sorted[s - 1].where());
        steps.push_back(d);
    }
    // The spacing is the smallest step; every step must be a whole multiple of it (within 1%),
    // more than one being a gap.
    const double spacing = steps.empty() ? 0.0 : *std::min_element(steps.begin(), steps.end());
    std::vector<int> place3d(sorted.size(), 0); // slice index of each file
    int filled = 0;
    for (std::size_t s = 1; s < sorted.size(); ++s) {
        const double ratio = steps[s - 1] / spacing;
        const double whole = std::round(ratio);
        if (std::abs(ratio - whole) > 0.01)
            throw Error(sorted[s].where(), "uneven slice spacing: " + fmt(steps[s - 1]) +
                                               " mm after " + sorted[s - 1].where() + ", " +
                                               fmt(spacing) + " mm elsewhere");
        if (whole > 1.0) {
            if (!options.allowGaps)
                throw Error(sorted[s].where(),
                            "a gap of " + fmt(whole - 1) + " missing slice(s) before it (" +
                                fmt(steps[s - 1]) + " mm after " + sorted[s - 1].where() + ", " +
                                fmt(spacing) + " mm elsewhere)");
            if (whole > 1e5)
                throw Error(sorted[s].where(), "a gap of " + fmt(whole - 1) + " slices");
            filled += int(whole) - 1;
        }
        place3d[s] = place3d[s - 1] + int(whole);
    }
    const int nz = place3d.back() + 1;
    mSlices.assign(std::size_t(nz), Slice{});
    for (std::size_t s = 0; s < sorted.size(); ++s) {
        int& last = mLastSliceOfFile[sorted[s].file];
        last = std::max(last, place3d[s]);
        Slice& sl = mSlices[std::size_t(place3d[s])];
        sl.file = sorted[s].file;
        sl.frame = sorted[s].frame;
        sl.frames = sorted[s].frames;
        sl.slope = sorted[s].slope;
        sl.intercept = sorted[s].intercept;
    }

    // The slice step: from the first to the last position (a tilt shears it off the normal);
    // every position must lie on that line.
    std::array<double, 3> step{};
    if (nz > 1) {
        for (int a = 0; a < 3; ++a)
            step[std::size_t(a)] =
                (sorted.back().position[std::size_t(a)] - sorted.front().position[std::size_t(a)]) /
                (nz - 1);
        const FileEntry& origin = sorted.front();
        for (std::size_t s = 0; s < sorted.size(); ++s) {
            double err = 0.0;
            for (int a = 0; a < 3; ++a) {
                const double expect =
                    origin.position[std::size_t(a)] + place3d[s] * step[std::size_t(a)];
                err = std::max(err, std::abs(sorted[s].position[std::size_t(a)] - expect));
            }
            if (err > 0.01 * spacing + 1e-3)
                throw Error(sorted[s].where(),
                            "slice position is off the line through the other slices by " +
                                fmt(err) + " mm");
        }
    } else {
        const double t = first.sliceSpacing > 0 ? first.sliceSpacing
                         : first.thickness > 0  ? first.thickness
                                                : 1.0;
        for (int a = 0; a < 3; ++a)
            step[std::size_t(a)] = n[std::size_t(a)] / nLen * t;
    }
    {
        const double stepLen = std::sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
        const double cosine = (step[0] * n[0] + step[1] * n[1] + step[2] * n[2]) / (stepLen * nLen);
        if (cosine < 0.99999)
            mNotes.push_back(path + ": slices are sheared (gantry tilt of " +
                             fmt(std::acos(std::min(1.0, cosine)) * 180.0 / M_PI) +
                             " degrees); the grid keeps the sheared geometry");
    }

    Affine m{};
    for (int r = 0; r < 3; ++r) {
        m[std::size_t(r * 4 + 0)] = o[std::size_t(r)] * first.pixelSpacing[1];
        m[std::size_t(r * 4 + 1)] = o[std::size_t(3 + r)] * first.pixelSpacing[0];
        m[std::size_t(r * 4 + 2)] = step[std::size_t(r)];
        m[std::size_t(r * 4 + 3)] = sorted.front().position[std::size_t(r)];
    }
    m[15] = 1.0;

    mInfo.nx = first.columns;
    mInfo.ny = first.rows;
    mInfo.nz = nz;
    mInfo.type = first.bits <= 8 ? SampleType::UInt8
                 : first.bits <= 16
                     ? (first.representation ? SampleType::Int16 : SampleType::UInt16)
                     : SampleType::Float;
    mInfo.format = "dicom";
    mInfo.indexToWorld = m;
    mInfo.physicalValues = true;
    mInfo.valueUnit = first.modality == "CT" ? "HU" : "";
    mInfo.rescaleSlope = first.slope;
    mInfo.rescaleIntercept = first.intercept;
    mInfo.description = (first.modality.empty() ? std::string("DICOM") : first.modality) +
                        " series " + mUid + ", " + countFiles(sorted) +
                        (first.description.empty() ? "" : " '" + first.description + "'");

    if (filled > 0) {
        // Fill with the smallest value of the slices beside the gaps: the background the grid
        // gets for the air around a scan.
        float lo = std::numeric_limits<float>::infinity();
        std::vector<float> buf(mInfo.sliceVoxels());
        for (int k = 1; k < nz; ++k) {
            if (!mSlices[std::size_t(k)].file.empty() || mSlices[std::size_t(k - 1)].file.empty())
                continue;
            int next = k;
            while (mSlices[std::size_t(next)].file.empty())
                ++next;
            for (int side : {k - 1, next}) {
                readOne(side, buf.data());
                lo = std::min(lo, *std::min_element(buf.begin(), buf.end()));
            }
        }
        mFill = lo;
        mNotes.push_back(path + ": filled " + std::to_string(filled) + " missing slice(s) with " +
                         fmt(lo));
    }
}

void DicomReader::readOne(int k, float* out) const {
    const Slice& s = mSlices[std::size_t(k)];
    const std::size_t n = mInfo.sliceVoxels();
    if (s.file.empty()) {
        std::fill(out, out + n, mFill);
        return;
    }
    if (s.frame < 0) {
        const DecodedPixels pixels = decodeDicomPixels(s.file, mInfo.nx, mInfo.ny, 1);
        convertFrame(pixels, s.file, n, 0, s.slope, s.intercept, out);
        return;
    }
    // A multi-frame file decodes once; it is let go after its last slice (slices come in
    // increasing order), and decoded again should an earlier one be asked for later.
    std::shared_ptr<const DecodedPixels> pixels;
    {
        std::lock_guard<std::mutex> lock(mDecodedMutex);
        auto& cached = mDecoded[s.file];
        if (!cached)
            cached = std::make_shared<const DecodedPixels>(
                decodeDicomPixels(s.file, mInfo.nx, mInfo.ny, s.frames));
        pixels = cached;
        if (k == mLastSliceOfFile.at(s.file))
            mDecoded.erase(s.file);
    }
    convertFrame(*pixels, s.file, n, s.frame, s.slope, s.intercept, out);
}

void DicomReader::readSlices(int k0, int count, float* out) {
    for (int k = k0; k < k0 + count; ++k)
        readOne(k, out + std::size_t(k - k0) * mInfo.sliceVoxels());
}

} // namespace scanvdb::io
