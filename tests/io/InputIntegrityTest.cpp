/// Damaged or lying input is refused, naming the file, rather than read as samples: gzip
/// streams are checked against their trailer (CRC-32 and length), NIfTI floats reach the
/// converter as stored (NaN included, which it refuses), a NIfTI vox_offset must point past the
/// header and inside the file, a NIfTI or NRRD map that no grid can take names its file, and a
/// PNG may not claim more pixels than its bytes can decode to. Every file is built here byte
/// by byte (gzip with stored deflate blocks, so that a flipped sample byte leaves the stream
/// decodable and only the CRC tells), so what is damaged is known without any reader's word.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/SourceFactory.h>

#include "support/TestSupport.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

void writeFile(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

template <typename T> void put(std::string& b, std::size_t at, T v) {
    std::memcpy(&b[at], &v, sizeof(T));
}

void putLe32(std::string& b, uint32_t v) {
    for (int i = 0; i < 4; ++i)
        b += char((v >> (8 * i)) & 0xff);
}

void putBe32(std::string& b, uint32_t v) {
    for (int i = 3; i >= 0; --i)
        b += char((v >> (8 * i)) & 0xff);
}

uint32_t crc(const std::string& bytes) {
    return uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), uInt(bytes.size())));
}

/// @a data as one gzip member (RFC 1952) of stored deflate blocks (RFC 1951, BTYPE 00): the
/// data appear in the file as they are, so a byte flipped there still decodes, and only the
/// trailer's CRC-32 tells.
std::string gzipStored(const std::string& data) {
    std::string g("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10);
    std::size_t at = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, data.size() - at);
        g += char(at + n == data.size() ? 1 : 0); // BFINAL, BTYPE 00
        g += char(n & 0xff);
        g += char(n >> 8);
        g += char(~n & 0xff);
        g += char((~n >> 8) & 0xff);
        g += data.substr(at, n);
        at += n;
    } while (at < data.size());
    putLe32(g, crc(data));
    putLe32(g, uint32_t(data.size()));
    return g;
}

/// Where byte @a at of @a data lies in gzipStored(@a data) (10-byte header, 5 bytes a block).
std::size_t storedOffset(std::size_t at) {
    return 10 + 5 * (at / 65535 + 1) + at;
}

/// Opens @a path as `convert` does and reads slices [k0, k0 + count) (all when count is 0);
/// returns the scanvdb::Error's message ("" when it reads).
std::string readError(const fs::path& path, int k0 = 0, int count = 0) {
    try {
        io::SourceOptions options;
        options.inputs = {path.string()};
        auto source = io::openSource(options);
        std::vector<float> slice(source->info().sliceVoxels());
        const int end = count ? k0 + count : source->info().nz;
        for (int k = k0; k < end; ++k)
            source->readSlices(k, 1, slice.data());
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Every slice of @a path, as the reader delivers them.
std::vector<float> readAll(const fs::path& path) {
    io::SourceOptions options;
    options.inputs = {path.string()};
    auto source = io::openSource(options);
    const io::VolumeInfo& info = source->info();
    std::vector<float> all(info.sliceVoxels() * std::size_t(info.nz));
    source->readSlices(0, info.nz, all.data());
    return all;
}

#define EXPECT_REFUSED(message, path, words)                                                       \
    do {                                                                                           \
        const std::string e_ = (message);                                                          \
        EXPECT_EQ(e_.rfind((path).string() + ": ", 0), 0u) << e_;                                  \
        EXPECT_NE(e_.find(words), std::string::npos) << e_;                                        \
        EXPECT_EQ(e_.find('\n'), std::string::npos) << e_;                                         \
    } while (0)

/// Slices of 8 KiB: zlib reads a gzip stream much shorter than a few of them whole at the first
/// read, its trailer included, and that would hide what reading only the samples misses.
constexpr int kNx = 64, kNy = 64, kNz = 40;
constexpr std::size_t kSliceBytes = std::size_t(kNx) * kNy * 2;

/// int16 samples of a volume, none zero, the last bytes 0xff (so that a gzip file cut before
/// its trailer ends in bytes that read as a huge recorded size).
std::string shortSamples() {
    std::string s(std::size_t(kNx) * kNy * kNz * 2, '\0');
    for (std::size_t q = 0; q < s.size() / 2; ++q)
        put<int16_t>(s, 2 * q, int16_t(1 + q % 30011));
    put<int16_t>(s, s.size() - 2, int16_t(-1));
    put<int16_t>(s, s.size() - 4, int16_t(-1));
    return s;
}

/// A single-file NIfTI-1 header (little endian) of kNx x kNy x kNz samples of @a datatype.
std::string nifti1(int16_t datatype, int16_t bitpix, float voxOffset = 352.f) {
    std::string h(352, '\0');
    put<int32_t>(h, 0, 348);
    const int16_t dim[8] = {3, kNx, kNy, kNz, 1, 1, 1, 1};
    std::memcpy(&h[40], dim, sizeof(dim));
    put<int16_t>(h, 70, datatype);
    put<int16_t>(h, 72, bitpix);
    const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    std::memcpy(&h[76], pixdim, sizeof(pixdim));
    put<float>(h, 108, voxOffset);
    std::memcpy(&h[344], "n+1\0", 4);
    return h;
}

std::string swapped(const std::string& bytes, std::size_t size) {
    std::string s = bytes;
    for (std::size_t p = 0; p < s.size(); p += size)
        std::reverse(s.begin() + std::ptrdiff_t(p), s.begin() + std::ptrdiff_t(p + size));
    return s;
}

const std::string kNrrdHeader = "NRRD0004\ntype: short\ndimension: 3\nsizes: 64 64 40\n"
                                "spacings: 1 1 1\nendian: little\nencoding: gzip\n\n";

} // namespace

TEST(InputIntegrity, GzipFilesAreBuiltRight) {
    // The hand-made gzip files below read back exactly: what the later tests damage is the
    // data, not the way the files are built.
    test::ScratchDir dir("gzip-good");
    const std::string samples = shortSamples();
    writeFile(dir / "a.nrrd", kNrrdHeader + gzipStored(samples));
    writeFile(dir / "a.nii.gz", gzipStored(nifti1(4, 16) + samples));
    for (const char* name : {"a.nrrd", "a.nii.gz"}) {
        const std::vector<float> v = readAll(dir / name);
        ASSERT_EQ(v.size(), samples.size() / 2) << name;
        for (std::size_t q = 0; q < v.size(); ++q) {
            int16_t s;
            std::memcpy(&s, &samples[2 * q], 2);
            ASSERT_EQ(v[q], float(s)) << name << " sample " << q;
        }
    }
}

TEST(InputIntegrity, DamagedGzipNrrdIsRefused) {
    test::ScratchDir dir("gzip-nrrd");
    const std::string samples = shortSamples();
    const std::string good = gzipStored(samples);
    const std::size_t head = kNrrdHeader.size();

    // One sample byte flipped in the middle of the volume: the stream still decodes, only its
    // CRC-32 tells. It used to convert, with the wrong value in slice 15.
    std::string flipped = kNrrdHeader + good;
    flipped[head + storedOffset(15 * kSliceBytes + 1001)] ^= 4;
    writeFile(dir / "flipped.nrrd", flipped);
    EXPECT_REFUSED(readError(dir / "flipped.nrrd"), dir / "flipped.nrrd",
                   "gzip data is damaged: incorrect data check");

    // The trailer cut off: the samples are all there, the proof is not.
    writeFile(dir / "cut.nrrd", kNrrdHeader + good.substr(0, good.size() - 8));
    EXPECT_REFUSED(readError(dir / "cut.nrrd"), dir / "cut.nrrd",
                   "gzip data is damaged: unexpected end of file");

    // The recorded length wrong.
    std::string length = kNrrdHeader + good;
    length[length.size() - 4] ^= 1;
    writeFile(dir / "length.nrrd", length);
    EXPECT_REFUSED(readError(dir / "length.nrrd"), dir / "length.nrrd",
                   "gzip data is damaged: incorrect length check");

    // A slab that ends before the last slice does not reach the trailer (docs/CONVERT.md); the
    // one that holds the last slice checks the whole stream, the slices before it included.
    EXPECT_EQ(readError(dir / "flipped.nrrd", 0, 20), "");
    EXPECT_REFUSED(readError(dir / "flipped.nrrd", 32, 8), dir / "flipped.nrrd",
                   "incorrect data check");
}

TEST(InputIntegrity, DamagedGzipNiftiIsRefused) {
    test::ScratchDir dir("gzip-nifti");
    const std::string file = nifti1(4, 16) + shortSamples();
    const std::string good = gzipStored(file);

    std::string flipped = good;
    flipped[storedOffset(352 + 15 * kSliceBytes + 1001)] ^= 0x40;
    writeFile(dir / "flipped.nii.gz", flipped);
    EXPECT_REFUSED(readError(dir / "flipped.nii.gz"), dir / "flipped.nii.gz",
                   "gzip data is damaged: incorrect data check");

    // Cut before the trailer, the file's last four bytes (0xff samples) read as a recorded
    // size of 4 GiB - 1: the size check passes and only reading to the end tells.
    writeFile(dir / "cut.nii.gz", good.substr(0, good.size() - 8));
    EXPECT_REFUSED(readError(dir / "cut.nii.gz"), dir / "cut.nii.gz",
                   "gzip data is damaged: unexpected end of file");

    EXPECT_EQ(readError(dir / "flipped.nii.gz", 0, 20), "");
    EXPECT_REFUSED(readError(dir / "flipped.nii.gz", 39, 1), dir / "flipped.nii.gz",
                   "incorrect data check");
}

TEST(InputIntegrity, NiftiNonFiniteFloatsReachTheConverter) {
    // niftilib's nifti_read_buffer() sets NaN and Inf floats to 0: the converter, which refuses
    // non-finite samples naming slice and voxel, never saw them.
    test::ScratchDir dir("nifti-nan");
    const std::size_t at = (5 * kNy + 4) * kNx + 3; // voxel (3, 4) of slice 5
    const std::size_t n = std::size_t(kNx) * kNy * kNz;
    struct Case {
        const char* name;
        int16_t datatype, bitpix;
        double bad;
        bool bigEndian;
    } cases[] = {
        {"nan32.nii", 16, 32, std::numeric_limits<double>::quiet_NaN(), false},
        {"inf32.nii", 16, 32, -std::numeric_limits<double>::infinity(), false},
        {"nan64.nii", 64, 64, std::numeric_limits<double>::quiet_NaN(), false},
        {"nan32be.nii", 16, 32, std::numeric_limits<double>::quiet_NaN(), true},
        {"inf64be.nii.gz", 64, 64, std::numeric_limits<double>::infinity(), true},
    };
    for (const Case& c : cases) {
        std::string samples(n * std::size_t(c.bitpix / 8), '\0');
        for (std::size_t q = 0; q < n; ++q) {
            const double v = q == at ? c.bad : 0.5 + double(q);
            if (c.bitpix == 32)
                put<float>(samples, 4 * q, float(v));
            else
                put<double>(samples, 8 * q, v);
        }
        std::string header = nifti1(c.datatype, c.bitpix);
        if (c.bigEndian) {
            // Every field this test sets, in the other byte order.
            std::string be = header;
            const std::string sizeField = swapped(header.substr(0, 4), 4);
            be.replace(0, 4, sizeField);
            be.replace(40, 16, swapped(header.substr(40, 16), 2));
            be.replace(70, 4, swapped(header.substr(70, 4), 2));
            be.replace(76, 36, swapped(header.substr(76, 36), 4));
            header = be;
            samples = swapped(samples, std::size_t(c.bitpix / 8));
        }
        const fs::path p = dir / c.name;
        const std::string file = header + samples;
        writeFile(p, fs::path(c.name).extension() == ".gz" ? gzipStored(file) : file);
        const std::vector<float> v = readAll(p);
        for (std::size_t q = 0; q < n; ++q) {
            if (q == at) {
                EXPECT_EQ(std::isnan(v[q]), std::isnan(c.bad)) << c.name << " " << v[q];
                EXPECT_FALSE(std::isfinite(v[q])) << c.name << " " << v[q];
            } else {
                ASSERT_EQ(v[q], float(0.5 + double(q))) << c.name << " sample " << q;
            }
        }
    }
}

TEST(InputIntegrity, NiftiVoxOffsetMustPointAtTheSamples) {
    test::ScratchDir dir("nifti-offset");
    const std::string samples = shortSamples();
    struct Case {
        const char* name;
        float offset;
        const char* words;
    } cases[] = {
        {"zero.nii", 0.f, "vox_offset 0 is not a byte offset"},
        {"negative.nii", -16.f, "vox_offset -16 is not a byte offset"},
        {"nan.nii", std::numeric_limits<float>::quiet_NaN(), "vox_offset nan is not a byte offset"},
        {"huge.nii", 1e20f, "vox_offset 1.00000002e+20 is not a byte offset"},
        {"header.nii", 348.f, "vox_offset 348 is not a byte offset"},
        {"fraction.nii", 352.5f, "vox_offset 352.5 is not a byte offset"},
        {"past.nii", 1000000.f,
         "vox_offset 1000000 lies past the end of the image data (328032 bytes"},
    };
    for (const Case& c : cases) {
        std::string header = nifti1(4, 16, c.offset);
        const fs::path p = dir / c.name;
        writeFile(p, header + samples);
        EXPECT_REFUSED(readError(p), p, c.words);
    }
    // A header of a pair says 0, the start of its .img: that stays read.
    std::string pair = nifti1(4, 16, 0.f).substr(0, 348);
    std::memcpy(&pair[344], "ni1\0", 4);
    writeFile(dir / "pair.hdr", pair);
    writeFile(dir / "pair.img", samples);
    EXPECT_EQ(readError(dir / "pair.hdr"), "");
    // And a single file whose samples start past an extension.
    std::string later = nifti1(4, 16, 368.f);
    later[348] = 0;
    writeFile(dir / "later.nii", later + std::string(16, '\0') + samples);
    EXPECT_EQ(readError(dir / "later.nii"), "");
}

TEST(InputIntegrity, UnusableGeometryNamesTheFile) {
    // The grid builder refuses these maps too, as "the input's geometry: ...", naming no file.
    test::ScratchDir dir("geometry");
    const std::string samples = shortSamples();
    std::string nanSform = nifti1(4, 16);
    put<int16_t>(nanSform, 254, 1); // sform_code
    const float rows[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    std::memcpy(&nanSform[280], rows, sizeof(rows));
    put<float>(nanSform, 284, std::numeric_limits<float>::quiet_NaN());
    writeFile(dir / "nan.nii", nanSform + samples);
    EXPECT_REFUSED(readError(dir / "nan.nii"), dir / "nan.nii",
                   "index-to-world map (sform) is not finite");

    std::string zeroSform = nifti1(4, 16);
    put<int16_t>(zeroSform, 254, 1);
    writeFile(dir / "zero.nii", zeroSform + samples);
    EXPECT_REFUSED(readError(dir / "zero.nii"), dir / "zero.nii",
                   "index-to-world map (sform) is singular or not affine");

    writeFile(dir / "flat.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 10 10 10\n"
                                 "space: left-posterior-superior\n"
                                 "space directions: (1,0,0) (2,0,0) (0,0,1)\n"
                                 "endian: little\nencoding: raw\n\n" +
                                     samples);
    EXPECT_REFUSED(readError(dir / "flat.nrrd"), dir / "flat.nrrd",
                   "index-to-world map (space directions) is singular or not affine");
}

namespace {

std::string pngChunk(const char* type, const std::string& data) {
    std::string c;
    putBe32(c, uint32_t(data.size()));
    const std::string body = std::string(type, 4) + data;
    c += body;
    putBe32(c, crc(body));
    return c;
}

/// A well-formed PNG header claiming @a width x @a height 8-bit gray pixels, with an IDAT of a
/// few compressed bytes: the file is tens of bytes, its claim up to terabytes.
std::string pngClaiming(uint32_t width, uint32_t height) {
    std::string ihdr;
    putBe32(ihdr, width);
    putBe32(ihdr, height);
    ihdr += std::string("\x08\x00\x00\x00\x00", 5); // depth 8, gray, deflate, filter 0, none
    const std::string row(16, '\0');
    std::string idat(compressBound(uLong(row.size())), '\0');
    uLongf length = uLongf(idat.size());
    compress2(reinterpret_cast<Bytef*>(&idat[0]), &length,
              reinterpret_cast<const Bytef*>(row.data()), uLong(row.size()), 9);
    idat.resize(length);
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) +
           pngChunk("IEND", "");
}

} // namespace

TEST(InputIntegrity, PngClaimingMorePixelsThanItsBytesHoldIsRefused) {
    test::ScratchDir dir("png-claim");
    for (uint32_t size : {100000u, 1000000u}) {
        const fs::path p = dir / ("claim" + std::to_string(size) + ".png");
        writeFile(p, pngClaiming(size, size));
        // Through the mosaic reader as `convert x.png --tile 1000x1000` opens it: it used to
        // allocate a row of tiles (4 GB at 10^6 pixels) before the data ran out.
        const auto start = std::chrono::steady_clock::now();
        std::string e;
        try {
            io::SourceOptions options;
            options.inputs = {p.string()};
            options.mosaic.tileWidth = options.mosaic.tileHeight = 1000;
            auto source = io::openSource(options);
            std::vector<float> slice(source->info().sliceVoxels());
            source->readSlices(0, 1, slice.data());
        } catch (const Error& x) {
            e = x.what();
        }
        EXPECT_REFUSED(e, p,
                       "pixels: their " + std::to_string(uint64_t(size) * size) +
                           " bytes cannot come from a file of");
        EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
    }
    // A PNG that compresses as well as deflate can (all zero) is not refused by the bound.
    const int side = 4096;
    const fs::path zeros = dir / "zeros.png";
    {
        std::vector<uint8_t> px(std::size_t(side) * side, 0);
        auto out = OIIO::ImageOutput::create(zeros.string());
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(side, side, 1, OIIO::TypeDesc::UINT8);
        spec.attribute("png:compressionLevel", 9);
        ASSERT_TRUE(out->open(zeros.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
        ASSERT_TRUE(out->close());
    }
    ASSERT_LT(fs::file_size(zeros), std::uintmax_t(side) * side / 900) << "not compressed hard";
    io::ImageFile image(zeros.string(), io::ChannelChoice::Auto);
    std::vector<float> rows(std::size_t(side) * 2);
    image.readRows(side - 2, 2, rows.data());
    EXPECT_EQ(rows[0], 0.f);
}
