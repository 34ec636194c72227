#include <scanvdb/core/FileName.h>
#include <scanvdb/io/NiftiReader.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/io/GzipStream.h>

#include <nifti2_io.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <vector>

namespace scanvdb::io {

namespace {

/// The uncompressed size a gzip file's trailer records (modulo 2^32), or -1.
int64_t gzipSize(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in || in.tellg() < 18)
        return -1;
    in.seekg(-4, std::ios::end);
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    if (!in)
        return -1;
    return int64_t(b[0]) | int64_t(b[1]) << 8 | int64_t(b[2]) << 16 | int64_t(b[3]) << 24;
}

/// A header field's value as the header holds it: "352", "1e+20", "nan".
std::string text(double v) {
    char s[32];
    std::snprintf(s, sizeof(s), "%.9g", v);
    return s;
}

/// niftilib trusts the header's dimension count (a NIfTI-2 dim[0] past 7 overruns its stack)
/// and reads text ("ASCII NIfTI") files too: before it sees @a path, the header must be a
/// binary NIfTI-1/Analyze (348 bytes) or NIfTI-2 (540 bytes) header, in either byte order,
/// with 1 to 7 dimensions, a scalar sample type scanvdb reads and a usable vox_offset. Plain
/// and gzip files are read alike (zlib reads both). Returns the vox_offset: where the samples
/// start in the image file.
int64_t checkNiftiHeader(const std::string& path) {
    unsigned char h[540] = {};
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f)
        throw Error(path, "cannot be opened");
    const int got = gzread(f, h, sizeof(h));
    if (got < 0) {
        // A small file is inflated whole by this first read, its trailer checked: zlib's
        // message is "<path>: what is wrong".
        int code = Z_OK;
        std::string why = gzerror(f, &code);
        const std::size_t colon = why.rfind(": ");
        if (colon != std::string::npos)
            why = why.substr(colon + 2);
        gzclose(f);
        throw Error(path, "gzip data is damaged: " + why);
    }
    gzclose(f);
    auto number = [&](int at, int bytes, bool swap) {
        uint64_t v = 0;
        for (int b = 0; b < bytes; ++b)
            v |= uint64_t(h[at + (swap ? bytes - 1 - b : b)]) << (8 * b);
        return v;
    };
    const uint64_t size = number(0, 4, false), swapped = number(0, 4, true);
    const bool swap = size != 348 && size != 540;
    const uint64_t hdr = swap ? swapped : size;
    if (got < 4 || (hdr != 348 && hdr != 540))
        throw Error(path, "is not a NIfTI-1 or NIfTI-2 file (no 348- or 540-byte header)");
    if (got < int(hdr))
        throw Error(path, "is truncated inside its " + std::to_string(hdr) + "-byte header");
    const int64_t dims = hdr == 348 ? int16_t(number(40, 2, swap)) : int64_t(number(16, 8, swap));
    if (dims < 1 || dims > 7)
        throw Error(path,
                    "header declares " + std::to_string(dims) + " dimensions; NIfTI has 1 to 7");
    // niftilib prints its own line for these (it sets a later dimension below 1 to 1 itself):
    // the reader's names the file.
    const int64_t nx = hdr == 348 ? int16_t(number(42, 2, swap)) : int64_t(number(24, 8, swap));
    if (nx < 1)
        throw Error(path, "has a first dimension of " + std::to_string(nx));
    const int type = int16_t(number(hdr == 348 ? 70 : 12, 2, swap));
    static const int kScalar[] = {DT_UINT8, DT_INT8,   DT_INT16,   DT_UINT16,
                                  DT_INT32, DT_UINT32, DT_FLOAT32, DT_FLOAT64};
    if (!nifti_datatype_is_valid(type, 1))
        throw Error(path, "header has the unknown sample type code " + std::to_string(type));
    if (std::find(std::begin(kScalar), std::end(kScalar), type) == std::end(kScalar))
        throw Error(path, std::string("holds ") + nifti_datatype_string(type) +
                              " samples; only scalar volumes are read");

    // niftilib turns a NIfTI-1 vox_offset (a float) into an int unchecked (NaN and 1e20 are
    // undefined behaviour) and raises one inside a single file's header to 348: the header
    // and its 4-byte extension flag would then be read as samples. A single file ("n+1",
    // "n+2") holds its samples after the header and that flag (352 or 544 bytes); a header of
    // a pair (.hdr/.img, and Analyze, which has no magic) may say 0, the start of the .img.
    const bool single =
        hdr == 348 ? std::memcmp(&h[344], "n+1", 4) == 0 : std::memcmp(&h[4], "n+2", 4) == 0;
    const int64_t least = single ? int64_t(hdr) + 4 : 0;
    const std::string where =
        single ? " (a single-file NIfTI holds its samples from byte " + std::to_string(least) + ")"
               : "";
    if (hdr == 348) {
        const uint32_t bits = uint32_t(number(108, 4, swap));
        float offset;
        std::memcpy(&offset, &bits, sizeof(offset));
        if (!(offset >= float(least) && offset <= float(INT_MAX)) || offset != std::floor(offset))
            throw Error(path, "header's vox_offset " + text(offset) +
                                  " is not a byte offset in the image file" + where);
        return int64_t(offset);
    }
    const int64_t offset = int64_t(number(168, 8, swap));
    if (offset < least)
        throw Error(path, "header's vox_offset " + std::to_string(offset) +
                              " is not a byte offset in the image file" + where);
    return offset;
}

/// The bytes of @a voxels samples of @a bytes each, times @a volumes; -1 past 2^62.
int64_t dataBytes(int64_t nx, int64_t ny, int64_t nz, int64_t bytes, int64_t volumes) {
    const long double n = (long double)nx * ny * nz * bytes * volumes;
    return n < (long double)(int64_t(1) << 62) ? int64_t(n) : -1;
}

} // namespace

bool isNiftiName(const std::string& path) {
    return core::hasSuffix(path, ".nii") || core::hasSuffix(path, ".nii.gz") ||
           core::hasSuffix(path, ".hdr") || core::hasSuffix(path, ".hdr.gz");
}

struct NiftiReader::Impl {
    nifti_image* header = nullptr;
    /// The image file, read here rather than through niftilib: nifti_read_buffer() sets every
    /// NaN and Inf float to 0 without a word, and znzlib stops where the samples end, before
    /// the gzip trailer that proves them (and hides zlib's errors).
    std::FILE* file = nullptr;
    std::unique_ptr<GzipStream> gz; ///< reads from file when it is gzip
    int64_t dataStart = 0;          ///< byte of the chosen volume's first sample in the image file
    int64_t next = 0;               ///< next slice the stream is at
    bool swap = false;              ///< samples are stored in the other byte order
    std::vector<char> buffer;

    /// Puts the stream at byte @a at of the (uncompressed) image file; false if it is not there.
    bool seek(int64_t at, int64_t from) {
        if (!gz)
            return fseeko(file, off_t(at), SEEK_SET) == 0;
        if (at < from) {
            gz->rewind();
            from = 0;
        }
        return gz->skip(uint64_t(at - from)) == uint64_t(at - from);
    }

    ~Impl() {
        gz.reset();
        if (file)
            std::fclose(file);
        if (header)
            nifti_image_free(header);
    }
};

NiftiReader::NiftiReader(const std::string& path, int volume)
    : mPath(path), mImpl(std::make_unique<Impl>()) {
    nifti_set_debug_level(0); // niftilib prints its own errors otherwise; ours name the file
    const int64_t voxOffset = checkNiftiHeader(path);
    nifti_image* h = nifti_image_read(path.c_str(), 0);
    if (!h)
        throw Error(path, "is not a readable NIfTI file (bad or truncated header)");
    mImpl->header = h;
    if (h->iname_offset != voxOffset) // checkNiftiHeader() read another header than niftilib
        throw Error(path, "niftilib reads the samples at byte " + std::to_string(h->iname_offset) +
                              ", the header's vox_offset says " + std::to_string(voxOffset));

    for (int d = 1; d <= 7; ++d)
        if (h->dim[d] < 1 && d <= h->dim[0])
            throw Error(path, "has a dimension below 1");
    for (int d = 5; d <= std::min<int64_t>(7, h->dim[0]); ++d)
        if (h->dim[d] > 1)
            throw Error(path, "has more than 4 dimensions");
    if (h->nx > INT_MAX / 2 || h->ny > INT_MAX / 2 || h->nz > INT_MAX / 2 || h->nx < 1 ||
        h->ny < 1 || h->nz < 1)
        throw Error(path, "has absurd dimensions " + std::to_string(h->nx) + "x" +
                              std::to_string(h->ny) + "x" + std::to_string(h->nz));
    const int64_t nt = h->dim[0] >= 4 ? std::max<int64_t>(1, h->nt) : 1;
    if (nt > 1 && volume < 0)
        throw ParameterError("volume",
                             "is 4D with " + std::to_string(nt) + " volumes: choose one (0 to " +
                                 std::to_string(nt - 1) + ")",
                             path);
    if (volume >= nt)
        throw ParameterError("volume",
                             "volume " + std::to_string(volume) + " does not exist (" +
                                 std::to_string(nt) + " volume(s))",
                             path);
    const int t = std::max(0, volume);

    SampleType type = SampleType::Float;
    switch (h->datatype) {
    case DT_UINT8:
        type = SampleType::UInt8;
        break;
    case DT_INT8:
    case DT_INT16:
        type = SampleType::Int16;
        break;
    case DT_UINT16:
        type = SampleType::UInt16;
        break;
    case DT_INT32:
    case DT_UINT32:
        type = SampleType::UInt32;
        break;
    case DT_FLOAT32:
    case DT_FLOAT64:
        type = SampleType::Float;
        break;
    default:
        throw Error(path, std::string("holds ") + nifti_datatype_string(h->datatype) +
                              " samples; only scalar volumes are read");
    }

    // The data the header claims must be in the file before anything is allocated.
    const int64_t volBytes = dataBytes(h->nx, h->ny, h->nz, h->nbyper, 1);
    const int64_t samples = dataBytes(h->nx, h->ny, h->nz, h->nbyper, t + 1);
    if (h->iname_offset < 0 || volBytes < 0 || samples < 0 ||
        samples > std::numeric_limits<int64_t>::max() - h->iname_offset)
        throw Error(path, "header claims an impossible data size or offset");
    const int64_t need = h->iname_offset + samples;
    std::error_code ec;
    const int64_t onDisk = int64_t(std::filesystem::file_size(h->iname, ec));
    if (ec)
        throw Error(h->iname, "cannot be read: " + ec.message());
    int64_t available = onDisk;
    if (core::hasSuffix(h->iname, ".gz")) {
        // The trailer holds the size modulo 2^32: exact below 4 GiB. Above, deflate's best
        // ratio (about 1032:1) bounds what the file can hold.
        const int64_t trailer = gzipSize(h->iname);
        available = need < (int64_t(1) << 32) ? trailer : std::min(need, onDisk * 1032);
    }
    if (h->iname_offset >= available)
        throw Error(path, "header's vox_offset " + std::to_string(h->iname_offset) +
                              " lies past the end of the image data (" + std::to_string(available) +
                              " bytes in " + h->iname + ")");
    if (available < need)
        throw Error(h->iname, "header claims " + std::to_string(need) + " bytes (" +
                                  std::to_string(h->nx) + "x" + std::to_string(h->ny) + "x" +
                                  std::to_string(h->nz) + " " + nifti_datatype_string(h->datatype) +
                                  "), the file holds " + std::to_string(available));

    mImpl->file = std::fopen(h->iname, "rb");
    if (!mImpl->file)
        throw Error(h->iname, "image data cannot be opened");
    // gzip or plain by the file's first bytes, as zlib's gzopen (which niftilib uses) decides.
    if (startsGzip(mImpl->file, 0))
        mImpl->gz = std::make_unique<GzipStream>(mImpl->file, 0, h->iname);
    mImpl->swap = h->swapsize > 1 && h->byteorder != nifti_short_order();
    mImpl->dataStart = h->iname_offset + t * volBytes;
    if (!mImpl->seek(mImpl->dataStart, 0))
        throw Error(h->iname, "cannot seek to volume " + std::to_string(t));

    nifti_dmat44 m;
    std::string source;
    if (h->sform_code > 0) {
        m = h->sto_xyz;
        source = "sform";
    } else if (h->qform_code > 0) {
        m = h->qto_xyz;
        source = "qform";
    } else {
        std::memset(&m, 0, sizeof(m));
        m.m[0][0] = h->dx > 0 ? h->dx : 1.0;
        m.m[1][1] = h->dy > 0 ? h->dy : 1.0;
        m.m[2][2] = h->dz > 0 ? h->dz : 1.0;
        m.m[3][3] = 1.0;
        source = "voxel sizes only (no sform or qform)";
    }
    Affine ras{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            ras[std::size_t(r * 4 + c)] = m.m[r][c];
    ras[12] = ras[13] = ras[14] = 0.0;
    ras[15] = 1.0;
    // The grid builder refuses such a map too, in a line that cannot name the file.
    if (const std::string problem = affineProblem(ras); !problem.empty())
        throw Error(path, "index-to-world map (" + source + ") " + problem);
    mInfo.indexToWorld = convertFrame(ras, WorldFrame::RAS); // negating x, y is its own inverse

    mInfo.nx = int(h->nx);
    mInfo.ny = int(h->ny);
    mInfo.nz = int(h->nz);
    mInfo.type = type;
    mInfo.format = "nifti";
    mInfo.physicalValues = true;
    if (h->scl_slope != 0.0 && std::isfinite(h->scl_slope) && std::isfinite(h->scl_inter)) {
        mInfo.rescaleSlope = h->scl_slope;
        mInfo.rescaleIntercept = h->scl_inter;
    }
    mInfo.description =
        std::string(h->nifti_type == NIFTI_FTYPE_ANALYZE ? "Analyze " : "NIfTI ") +
        nifti_datatype_string(h->datatype) + ", geometry from the " + source +
        (linearDeterminant(ras) < 0 ? " (mirrored storage)" : "") +
        (nt > 1 ? ", volume " + std::to_string(t) + " of " + std::to_string(nt) : "");
}

NiftiReader::~NiftiReader() = default;

void NiftiReader::readSlices(int k0, int count, float* out) {
    nifti_image* h = mImpl->header;
    const std::size_t n = mInfo.sliceVoxels();
    const int64_t sliceBytes = int64_t(n) * h->nbyper;
    if (k0 != mImpl->next) {
        if (!mImpl->seek(mImpl->dataStart + k0 * sliceBytes,
                         mImpl->dataStart + mImpl->next * sliceBytes))
            throw Error(mPath, "cannot seek to slice " + std::to_string(k0));
    }
    mImpl->buffer.resize(std::size_t(sliceBytes));
    const double slope = mInfo.rescaleSlope, inter = mInfo.rescaleIntercept;
    for (int k = k0; k < k0 + count; ++k) {
        char* to = mImpl->buffer.data();
        const std::size_t got = mImpl->gz ? mImpl->gz->read(to, std::size_t(sliceBytes))
                                          : std::fread(to, 1, std::size_t(sliceBytes), mImpl->file);
        if (got != std::size_t(sliceBytes))
            throw Error(mPath, "truncated: slice " + std::to_string(k) + " cannot be read");
        // The gzip trailer (CRC-32 and length) is the only proof that the samples are the ones
        // written: once the chosen volume's last slice is read, the rest of the stream is read
        // to check it. A slab of a split conversion that ends before the last slice checks
        // nothing; the slab that holds the last slice has read the whole stream up to it and
        // checks it all.
        if (k == mInfo.nz - 1 && mImpl->gz)
            mImpl->gz->verifyToEnd();
        if (mImpl->swap)
            for (std::size_t p = 0; p < std::size_t(sliceBytes); p += std::size_t(h->swapsize))
                std::reverse(&mImpl->buffer[p], &mImpl->buffer[p + std::size_t(h->swapsize)]);
        float* o = out + std::size_t(k - k0) * n;
        auto convert = [&](auto tag) {
            using T = decltype(tag);
            const T* p = reinterpret_cast<const T*>(mImpl->buffer.data());
            for (std::size_t q = 0; q < n; ++q)
                o[q] = float(double(p[q]) * slope + inter);
        };
        switch (h->datatype) {
        case DT_UINT8:
            convert(uint8_t{});
            break;
        case DT_INT8:
            convert(int8_t{});
            break;
        case DT_INT16:
            convert(int16_t{});
            break;
        case DT_UINT16:
            convert(uint16_t{});
            break;
        case DT_INT32:
            convert(int32_t{});
            break;
        case DT_UINT32:
            convert(uint32_t{});
            break;
        case DT_FLOAT32:
            convert(float{});
            break;
        case DT_FLOAT64:
            convert(double{});
            break;
        default:
            throw Error(mPath, "unsupported sample type");
        }
    }
    mImpl->next = k0 + count;
}

} // namespace scanvdb::io
