#include <scanvdb/core/FileName.h>
#include <scanvdb/io/NrrdReader.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/io/GzipStream.h>

#include <teem/nrrd.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

namespace scanvdb::io {

namespace {

/// The innermost of Teem's chained messages ("[nrrd] function: problem"), without the
/// function name: one line that says what is wrong.
std::string teemError() {
    char* err = biffGetDone(NRRD);
    std::string s = err ? err : "unknown error";
    std::free(err);
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ')
        s.pop_back();
    const std::size_t last = s.rfind("] ");
    if (last != std::string::npos)
        s = s.substr(last + 2);
    const std::size_t colon = s.find(": ");
    if (colon != std::string::npos && s.find(' ') > colon)
        s = s.substr(colon + 2);
    return s;
}

/// What Teem must not see. It reads other formats too (PNM, VTK, PNG, plain text numbers),
/// and its text reader leaks on a bad file: the file must start with a NRRD magic (NRRD0001
/// to NRRD0005). Its field parsers quote a bad value into a fixed-size message buffer, and a
/// field line of about a thousand characters smashes its stack: header lines other than
/// comments and key/value pairs (which it stores, never quotes) must be short; real ones are
/// a few hundred characters at most (a 3D "space directions" is about 230).
void checkNrrdHeader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(path, "cannot be opened");
    char magic[8] = {};
    in.read(magic, 8);
    if (!in || std::memcmp(magic, "NRRD000", 7) != 0 || magic[7] < '1' || magic[7] > '5')
        throw Error(path, "is not a NRRD file (it does not start with NRRD0001 to NRRD0005)");
    constexpr std::size_t kLongest = 512;
    std::size_t length = 8, lineNumber = 1; // line 1: the magic
    bool comment = false, keyValue = false;
    char previous = 0;
    for (int c; (c = in.get()) != EOF; previous = char(c)) {
        if (c == '\n') {
            if (previous == '\r')
                --length; // CR LF
            if (length > kLongest && !comment && !keyValue)
                throw Error(path, "header line " + std::to_string(lineNumber) + " is " +
                                      std::to_string(length) + " characters long (at most " +
                                      std::to_string(kLongest) + " are read)");
            if (length == 0)
                return; // the blank line that ends the header
            ++lineNumber;
            length = 0;
            comment = keyValue = false;
            continue;
        }
        if (c == '\0') // Teem would cut the line there, at a length this does not see
            throw Error(path, "header line " + std::to_string(lineNumber) + " holds a NUL byte");
        if (length == 0 && c == '#')
            comment = true;
        keyValue = keyValue || (previous == ':' && c == '=');
        ++length;
    }
}

} // namespace

bool isNrrdName(const std::string& path) {
    return core::hasSuffix(path, ".nrrd") || core::hasSuffix(path, ".nhdr");
}

struct NrrdReader::Impl {
    Nrrd* nrrd = nullptr;
    NrrdIoState* nio = nullptr;
    std::unique_ptr<GzipStream> gz; ///< reads from raw, for the gzip encoding
    /// The data file Teem left open (keepNrrdDataFileOpen): Teem never closes it, so this does.
    std::FILE* raw = nullptr;
    bool swap = false;
    int type = 0;
    std::size_t bytes = 0; ///< per sample
    std::vector<unsigned char> buffer;
    int next = 0; ///< the slice the stream is at

    ~Impl() {
        gz.reset();
        if (nio && nio->dataFile)
            std::fclose(nio->dataFile);
        if (nio) {
            nio->dataFile = nullptr;
            nrrdIoStateNix(nio);
        }
        if (nrrd)
            nrrdNuke(nrrd);
    }
};

NrrdReader::NrrdReader(const std::string& path) : mPath(path), mImpl(std::make_unique<Impl>()) {
    checkNrrdHeader(path);
    Impl& im = *mImpl;
    im.nrrd = nrrdNew();
    im.nio = nrrdIoStateNew();
    im.nio->skipData = 1;             // the header only: slices are streamed below
    im.nio->keepNrrdDataFileOpen = 1; // at the first sample
    if (nrrdLoad(im.nrrd, path.c_str(), im.nio))
        throw Error(path, "is not a readable NRRD: " + teemError());
    const Nrrd* n = im.nrrd;
    if (n->dim != 3)
        throw Error(path,
                    "has " + std::to_string(n->dim) + " axes; only 3D scalar volumes are read");
    for (int a = 0; a < 3; ++a)
        if (n->axis[a].size < 1 || n->axis[a].size > std::size_t(INT_MAX / 2))
            throw Error(path, "has absurd dimensions");
    switch (n->type) {
    case nrrdTypeUChar:
        mInfo.type = SampleType::UInt8;
        break;
    case nrrdTypeChar:
    case nrrdTypeShort:
        mInfo.type = SampleType::Int16;
        break;
    case nrrdTypeUShort:
        mInfo.type = SampleType::UInt16;
        break;
    case nrrdTypeInt:
    case nrrdTypeUInt:
        mInfo.type = SampleType::UInt32;
        break;
    case nrrdTypeFloat:
    case nrrdTypeDouble:
        mInfo.type = SampleType::Float;
        break;
    default:
        throw Error(path, "holds 64-bit integer or block samples; not read");
    }
    im.type = n->type;
    im.bytes = nrrdTypeSize[n->type];
    const bool gzip = im.nio->encoding == nrrdEncodingGzip;
    if (!gzip && im.nio->encoding != nrrdEncodingRaw)
        throw Error(path, std::string("uses the ") + im.nio->encoding->name +
                              " encoding; raw and gzip are read");
    if (im.nio->dataFNArr->len > 1)
        throw Error(path, "spreads its data over several files; not read");
    im.raw = im.nio->dataFile;
    if (!im.raw)
        throw Error(path, "data file cannot be opened");
    im.swap = im.bytes > 1 && im.nio->endian != airMyEndian();

    mInfo.nx = int(n->axis[0].size);
    mInfo.ny = int(n->axis[1].size);
    mInfo.nz = int(n->axis[2].size);
    const long start = std::ftell(im.raw);
    const std::size_t need = mInfo.sliceVoxels() * std::size_t(mInfo.nz) * im.bytes;
    if (!gzip) {
        std::fseek(im.raw, 0, SEEK_END);
        const long end = std::ftell(im.raw);
        if (start < 0 || end < start || std::size_t(end - start) < need)
            throw Error(path, "header claims " + std::to_string(need) +
                                  " bytes of samples, the data file holds " +
                                  std::to_string(end - std::max(0L, start)));
        std::fseek(im.raw, start, SEEK_SET);
    } else {
        if (start < 0)
            throw Error(path, "data file cannot be read");
        im.gz = std::make_unique<GzipStream>(im.raw, int64_t(start), path);
    }

    // Geometry.
    Affine m{};
    m[15] = 1.0;
    const int space = n->space;
    if (n->spaceDim == 3) {
        double sign[3] = {1, 1, 1};
        if (space == nrrdSpaceRightAnteriorSuperior)
            sign[0] = sign[1] = -1;
        else if (space == nrrdSpaceLeftAnteriorSuperior)
            sign[1] = -1;
        else if (space != nrrdSpaceLeftPosteriorSuperior && space != nrrdSpaceScannerXYZ)
            throw Error(path, "space is not LPS, RAS or LAS; its world frame is unknown");
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r)
                m[std::size_t(r * 4 + c)] = sign[r] * n->axis[c].spaceDirection[r];
        for (int r = 0; r < 3; ++r)
            m[std::size_t(r * 4 + 3)] =
                std::isfinite(n->spaceOrigin[r]) ? sign[r] * n->spaceOrigin[r] : 0.0;
    } else {
        for (int a = 0; a < 3; ++a) {
            const double s = n->axis[a].spacing;
            m[std::size_t(a * 5)] = std::isfinite(s) && s > 0 ? s : 1.0;
        }
    }
    for (double v : m)
        if (!std::isfinite(v))
            throw Error(path, "has incomplete space directions");
    if (const std::string problem = affineProblem(m); !problem.empty())
        throw Error(path, "index-to-world map (space directions) " + problem);
    mInfo.indexToWorld = m;
    mInfo.format = "nrrd";
    mInfo.physicalValues = true;
    mInfo.description =
        std::string("NRRD ") + airEnumStr(nrrdType, n->type) + ", " + im.nio->encoding->name +
        (n->spaceDim == 3 ? std::string(", space ") + airEnumStr(nrrdSpace, space) : ", no space");
}

NrrdReader::~NrrdReader() = default;

void NrrdReader::readSlices(int k0, int count, float* out) {
    Impl& im = *mImpl;
    const std::size_t n = mInfo.sliceVoxels();
    const std::size_t sliceBytes = n * im.bytes;
    im.buffer.resize(sliceBytes);
    // Slices come in increasing order, each once; a slab of a split conversion starts past
    // slice 0: the stream (often gzip, which cannot seek) reads its way there.
    if (k0 < im.next)
        throw Error(mPath, "slice " + std::to_string(k0) + " requested after slice " +
                               std::to_string(im.next - 1) + " (slices are read in order)");
    auto readOne = [&](int k) {
        const bool ok = im.gz ? im.gz->read(im.buffer.data(), sliceBytes) == sliceBytes
                              : std::fread(im.buffer.data(), 1, sliceBytes, im.raw) == sliceBytes;
        if (!ok)
            throw Error(mPath,
                        "truncated or damaged: slice " + std::to_string(k) + " cannot be read");
        im.next = k + 1;
        // The gzip trailer (CRC-32 and length) is the only proof that the samples are the ones
        // written: once the last slice is read, the rest of the stream is read to check it.
        // A slab of a split conversion that ends before the last slice checks nothing; the slab
        // that holds the last slice has read the whole stream and checks it all.
        if (im.gz && im.next == mInfo.nz)
            im.gz->verifyToEnd();
    };
    while (im.next < k0)
        readOne(im.next);
    for (int k = 0; k < count; ++k) {
        readOne(k0 + k);
        if (im.swap)
            for (std::size_t p = 0; p < sliceBytes; p += im.bytes)
                std::reverse(&im.buffer[p], &im.buffer[p + im.bytes]);
        float* o = out + std::size_t(k) * n;
        auto convert = [&](auto tag) {
            using T = decltype(tag);
            for (std::size_t q = 0; q < n; ++q) {
                T v;
                std::memcpy(&v, &im.buffer[q * sizeof(T)], sizeof(T));
                o[q] = float(v);
            }
        };
        switch (im.type) {
        case nrrdTypeUChar:
            convert(uint8_t{});
            break;
        case nrrdTypeChar:
            convert(int8_t{});
            break;
        case nrrdTypeShort:
            convert(int16_t{});
            break;
        case nrrdTypeUShort:
            convert(uint16_t{});
            break;
        case nrrdTypeInt:
            convert(int32_t{});
            break;
        case nrrdTypeUInt:
            convert(uint32_t{});
            break;
        case nrrdTypeFloat:
            convert(float{});
            break;
        case nrrdTypeDouble:
            convert(double{});
            break;
        default:
            throw Error(mPath, "unsupported sample type");
        }
    }
}

} // namespace scanvdb::io
