/// Scanner formats fed damaged files (each once found by fuzz/FuzzDicom, FuzzNifti, FuzzNrrd):
/// one scanvdb::Error naming the file, no crash, nothing printed by the libraries underneath,
/// and no file left open.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/SourceFactory.h>

#include "support/TestSupport.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

/// Opens @a path as `convert` does, reads every slice; returns the scanvdb::Error's message
/// ("" when it reads).
std::string readError(const fs::path& path) {
    try {
        io::SourceOptions options;
        options.inputs = {path.string()};
        auto source = io::openSource(options);
        std::vector<float> slice(source->info().sliceVoxels());
        for (int k = 0; k < source->info().nz; ++k)
            source->readSlices(k, 1, slice.data());
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

void writeFile(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

template <typename T> void put(std::string& b, std::size_t at, T v) {
    std::memcpy(&b[at], &v, sizeof(T));
}

int openFiles() {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd"))
        ++n;
    return n;
}

/// A NIfTI-1 header (little endian) of 2x2x2 samples of @a datatype, @a bitpix bits each.
std::string nifti1(int16_t datatype, int16_t bitpix) {
    std::string h(352, '\0');
    put<int32_t>(h, 0, 348);
    const int16_t dim[8] = {3, 2, 2, 2, 1, 1, 1, 1};
    std::memcpy(&h[40], dim, sizeof(dim));
    put<int16_t>(h, 70, datatype);
    put<int16_t>(h, 72, bitpix);
    const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    std::memcpy(&h[76], pixdim, sizeof(pixdim));
    put<float>(h, 108, 352.f);
    std::memcpy(&h[344], "n+1\0", 4);
    return h + std::string(8 * std::size_t(bitpix / 8), '\x01');
}

} // namespace

TEST(ScanFileHostile, NrrdReaderClosesItsDataFile) {
    test::ScratchDir dir("nrrd-fd");
    const std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\n"
                               "spacings: 1 1 1\nencoding: raw\n";
    writeFile(dir / "a.nrrd", header + "\n" + std::string(24, '\x07'));
    writeFile(dir / "d.nhdr", header + "data file: d.raw\n");
    writeFile(dir / "d.raw", std::string(24, '\x07'));
    const int before = openFiles();
    for (int i = 0; i < 20; ++i) {
        EXPECT_EQ(readError(dir / "a.nrrd"), "");
        EXPECT_EQ(readError(dir / "d.nhdr"), "");
    }
    // Each reader used to keep its data file open: 40 descriptors after 40 readers.
    EXPECT_EQ(openFiles(), before);
}

TEST(ScanFileHostile, Nifti2WithTooManyDimensionsIsRefused) {
    // niftilib copies dim[1..dim[0]] into a fixed array: dim[0] = 2^32 + 3 overran its stack.
    test::ScratchDir dir("nifti2-dims");
    std::string h(544, '\0');
    put<int32_t>(h, 0, 540);
    std::memcpy(&h[4], "n+2\0\r\n\032\n", 8);
    put<int16_t>(h, 12, 2); // DT_UINT8
    put<int16_t>(h, 14, 8);
    const int64_t dim[8] = {(int64_t(1) << 32) + 3, 2, 2, 2, 1, 1, 1, 1};
    std::memcpy(&h[16], dim, sizeof(dim));
    put<int64_t>(h, 168, 544);
    const fs::path p = dir / "dims.nii";
    writeFile(p, h + std::string(8, '\x01'));
    const std::string e = readError(p);
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("4294967299 dimensions"), std::string::npos) << e;
}

TEST(ScanFileHostile, Nifti2DataOffsetNearTheLimitIsRefused) {
    // NIfTI-2 holds the data offset as a 64-bit integer: an offset near 2^63 plus the data's
    // size overflowed the sum compared with the file's size (found by FuzzNifti in CI).
    test::ScratchDir dir("nifti2-offset");
    std::string h(544, '\0');
    put<int32_t>(h, 0, 540);
    std::memcpy(&h[4], "n+2\0\r\n\032\n", 8);
    put<int16_t>(h, 12, 2); // DT_UINT8
    put<int16_t>(h, 14, 8);
    const int64_t dim[8] = {3, 2, 2, 2, 1, 1, 1, 1};
    std::memcpy(&h[16], dim, sizeof(dim));
    put<int64_t>(h, 168, std::numeric_limits<int64_t>::max() - 4);
    const fs::path p = dir / "offset.nii";
    writeFile(p, h + std::string(8, '\x01'));
    const std::string e = readError(p);
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("header claims an impossible data size or offset"), std::string::npos) << e;
}

TEST(ScanFileHostile, NiftiHeaderProblemsAreOneLineOfOurs) {
    test::ScratchDir dir("nifti-header");
    // The good file first: the checks below refuse what is wrong, not every file.
    writeFile(dir / "u8.nii", nifti1(2, 8));
    EXPECT_EQ(readError(dir / "u8.nii"), "");

    struct Case {
        std::string name, bytes, expect;
    };
    const Case cases[] = {
        {"code.nii", nifti1(7, 8), "unknown sample type code 7"},
        {"nx.nii",
         [] {
             std::string b = nifti1(2, 8);
             put<int16_t>(b, 42, 0);
             return b;
         }(),
         "has a first dimension of 0"},
        {"rgb.nii", nifti1(128, 24), "RGB24 samples"},
        {"ascii.nii", "<nifti_image\n  ni_type = 'NIFTI-1+'\n  ni_dimen = '3'\n/>\n",
         "not a NIfTI-1 or NIfTI-2 file"},
        {"cut.nii", nifti1(2, 8).substr(0, 200), "truncated inside its 348-byte header"},
    };
    for (const Case& c : cases) {
        writeFile(dir / c.name, c.bytes);
        testing::internal::CaptureStderr();
        const std::string e = readError(dir / c.name);
        const std::string printed = testing::internal::GetCapturedStderr();
        EXPECT_NE(e.find((dir / c.name).string()), std::string::npos) << e;
        EXPECT_NE(e.find(c.expect), std::string::npos) << c.name << ": " << e;
        EXPECT_EQ(printed, "") << c.name; // niftilib printed "** ERROR: ..." of its own
    }
}

TEST(ScanFileHostile, DicomUnknownValueRepresentationIsRefused) {
    // (0002,0000) with VR "WL": GDCM re-reads the meta group as implicit VR and asserts.
    test::ScratchDir dir("dicom-vr");
    std::string f(128, '\0');
    f += "DICM";
    f += std::string("\x02\x00\x00\x00WL\x04\x00", 8) + std::string("\x1a\x00\x00\x00", 4);
    f += std::string("\x02\x00\x10\x00UI\x14\x00", 8) + "1.2.840.10008.1.2.1";
    f += '\0';
    f += std::string("\x20\x00\x0e\x00UI\x04\x001.2\0", 12);
    f += std::string("\x28\x00\x10\x00US\x02\x00\x02\x00", 10);
    f += std::string("\x28\x00\x11\x00US\x02\x00\x02\x00", 10);
    f += std::string("\xe0\x7f\x10\x00OW\0\0\x08\x00\x00\x00", 12) + std::string(8, '\x01');
    const fs::path p = dir / "IM0";
    writeFile(p, f);
    const std::string e = readError(p);
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_NE(e.find("no valid value representation"), std::string::npos) << e;
}

TEST(ScanFileHostile, NrrdNamedFilesInOtherFormatsAreRefused) {
    // Teem reads plain text numbers and PNM too (its text reader leaked on a bad one): a .nrrd
    // must be NRRD.
    test::ScratchDir dir("nrrd-magic");
    const std::pair<const char*, std::string> cases[] = {
        {"numbers.nrrd", "1 2 3\n4 5 6\n"},
        {"image.nrrd", std::string("P5\n2 2\n255\n") + std::string(4, '\x10')},
        {"old.nhdr", "NRRD0009\ntype: uchar\n"},
    };
    for (const auto& [name, bytes] : cases) {
        writeFile(dir / name, bytes);
        const std::string e = readError(dir / name);
        EXPECT_NE(e.find((dir / name).string() + ": is not a NRRD file"), std::string::npos) << e;
    }
}

TEST(ScanFileHostile, NrrdHeaderLinesTeemWouldQuoteMustBeShort) {
    // Teem quotes a bad field value into a fixed-size message buffer: a 1100-character
    // "sizes" line smashed its stack (abort). Long comments and key/value pairs, which it
    // stores without quoting, still read, and so do CR LF headers.
    test::ScratchDir dir("nrrd-lines");
    const std::string fields = "type: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
    const std::string samples(8, '\x05');
    writeFile(dir / "long.nrrd", "NRRD0004\n# " + std::string(2000, 'c') + "\nnote:=" +
                                     std::string(2000, 'v') + "\n" + fields + "\n" + samples);
    EXPECT_EQ(readError(dir / "long.nrrd"), "");
    std::string crlf = "NRRD0004\n" + fields;
    for (std::size_t at = 0; (at = crlf.find('\n', at)) != std::string::npos; at += 2)
        crlf.insert(at, "\r");
    writeFile(dir / "crlf.nrrd", crlf + "\r\n" + samples);
    EXPECT_EQ(readError(dir / "crlf.nrrd"), "");

    writeFile(dir / "sizes.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: " +
                                      std::string(1100, 'A') + "\nencoding: raw\n\n" + samples);
    EXPECT_NE(readError(dir / "sizes.nrrd")
                  .find((dir / "sizes.nrrd").string() + ": header line 4 is 1107 characters long"),
              std::string::npos);
    writeFile(dir / "nul.nhdr", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2" +
                                    std::string(1, '\0') + std::string(1100, 'A') + "\n");
    EXPECT_NE(readError(dir / "nul.nhdr").find("header line 4 holds a NUL byte"),
              std::string::npos);
}

TEST(ScanFileHostile, DicomElementsInsideSequencesAreBoundedToo) {
    // An element inside an item of a defined-length sequence declares 1.9 GB: GDCM allocated
    // that much before reading it, since only top-level elements were checked against the file.
    test::ScratchDir dir("dicom-item");
    auto le16 = [](unsigned v) { return std::string{char(v & 255), char(v >> 8)}; };
    auto le32 = [&](uint32_t v) { return le16(v & 0xffff) + le16(v >> 16); };
    std::string f(128, '\0');
    f += "DICM";
    f += std::string("\x02\x00\x10\x00UI", 6) + le16(20) + std::string("1.2.840.10008.1.2.1\0", 20);
    f += std::string("\x20\x00\x0e\x00UI", 6) + le16(4) + std::string("1.2\0", 4);
    f += std::string("\x28\x00\x10\x00US", 6) + le16(2) + le16(2);
    f += std::string("\x28\x00\x11\x00US", 6) + le16(2) + le16(2);
    const std::string inner = std::string("\x40\x00\x60\xa1UT\0\0", 8) + le32(0x75000000) + "x";
    const std::string item =
        std::string("\xfe\xff\x00\xe0", 4) + le32(uint32_t(inner.size())) + inner;
    f += std::string("\x40\x00\x00\x01SQ\0\0", 8) + le32(uint32_t(item.size())) + item;
    f += std::string("\xe0\x7f\x10\x00OW\0\0", 8) + le32(8) + std::string(8, '\x01');
    const fs::path p = dir / "IM0";
    writeFile(p, f);
    const std::string e = readError(p);
    EXPECT_NE(e.find(p.string() + ": damaged or truncated DICOM"), std::string::npos) << e;
    EXPECT_NE(e.find("(0040,A160) needs 1962934272 bytes"), std::string::npos) << e;
}

namespace {

/// A 2x2 16-bit explicit-VR little-endian DICOM file whose image geometry carries @a geometry
/// (whole elements) and whose pixel data is @a pixels (a whole element, or more).
std::string smallDicom(const std::string& transferSyntax, const std::string& geometry,
                       const std::string& pixels) {
    auto le16 = [](unsigned v) { return std::string{char(v & 255), char(v >> 8)}; };
    std::string ts = transferSyntax;
    if (ts.size() % 2)
        ts += '\0';
    std::string f(128, '\0');
    f += "DICM";
    f += std::string("\x02\x00\x10\x00UI", 6) + le16(unsigned(ts.size())) + ts;
    f += std::string("\x20\x00\x0e\x00UI", 6) + le16(4) + std::string("1.2\0", 4);
    f += geometry;
    f += std::string("\x28\x00\x02\x00US", 6) + le16(2) + le16(1);
    f += std::string("\x28\x00\x04\x00"
                     "CS",
                     6) +
         le16(12) + "MONOCHROME2 ";
    f += std::string("\x28\x00\x10\x00US", 6) + le16(2) + le16(2);
    f += std::string("\x28\x00\x11\x00US", 6) + le16(2) + le16(2);
    f += std::string("\x28\x00\x00\x01US", 6) + le16(2) + le16(16);
    f += std::string("\x28\x00\x01\x01US", 6) + le16(2) + le16(16);
    f += std::string("\x28\x00\x02\x01US", 6) + le16(2) + le16(15);
    f += std::string("\x28\x00\x03\x01US", 6) + le16(2) + le16(0);
    return f + pixels;
}

} // namespace

TEST(ScanFileHostile, DicomGeometryWithTheWrongValueRepresentationIsRefused) {
    // Image Position (Patient) written as CS, Image Orientation as AS: GDCM's typed attributes
    // assert that the VR is compatible with the dictionary's DS and abort the process.
    test::ScratchDir dir("dicom-geometry-vr");
    const std::string pixels =
        std::string("\xe0\x7f\x10\x00OW\0\0\x08\x00\x00\x00", 12) + std::string(8, '\x01');
    const struct {
        std::string element, expect;
    } cases[] = {
        {std::string("\x20\x00\x32\x00"
                     "CS\x0c\x00"
                     "0\\0\\1.500000",
                     20),
         "(0020,0032) has the value representation CS, where the DICOM dictionary gives DS"},
        {std::string("\x20\x00\x37\x00"
                     "AS\x0c\x00"
                     "1\\0\\0\\0\\1\\0",
                     20),
         "(0020,0037) has the value representation AS, where the DICOM dictionary gives DS"},
    };
    int i = 0;
    for (const auto& c : cases) {
        const fs::path p = dir / ("IM" + std::to_string(i++));
        writeFile(p, smallDicom("1.2.840.10008.1.2.1", c.element, pixels));
        const std::string e = readError(p);
        EXPECT_NE(e.find(p.string() + ": damaged or truncated DICOM"), std::string::npos) << e;
        EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    }
    // The same elements with their dictionary VR read.
    const fs::path good = dir / "good";
    writeFile(good, smallDicom("1.2.840.10008.1.2.1",
                               std::string("\x20\x00\x32\x00"
                                           "DS\x0c\x00"
                                           "0\\0\\1.500000",
                                           20) +
                                   std::string("\x20\x00\x37\x00"
                                               "DS\x0c\x00"
                                               "1\\0\\0\\0\\1\\0",
                                               20),
                               pixels));
    EXPECT_EQ(readError(good), "");
}

TEST(ScanFileHostile, DicomDelimitersDeclareNoLength) {
    // Encapsulated pixel data whose sequence delimiter declares 2 GiB: GDCM reads it as one
    // more fragment and allocated the 2 GiB before reading.
    test::ScratchDir dir("dicom-delimiter");
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    const std::string fragments = std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
                                  std::string("\xfe\xff\x00\xe0", 4) + le32(0) +
                                  std::string("\xfe\xff\x00\xe0", 4) + le32(28) +
                                  // SOI, a JPEG-LS frame header of 16-bit 2x2 grey, a scan
                                  // header, EOI
                                  std::string("\xff\xd8\xff\xf7\x00\x0b\x10\x00\x02\x00\x02"
                                              "\x01\x01\x11\x00\xff\xda\x00\x08\x01\x01\x00"
                                              "\x00\x00\x00\xff\xd9\x00",
                                              28) +
                                  std::string("\xfe\xff\xdd\xe0", 4);
    const fs::path p = dir / "IM0";
    writeFile(p, smallDicom("1.2.840.10008.1.2.4.80", "", fragments + le32(0x80000000u)));
    const std::string e = readError(p);
    EXPECT_NE(e.find(p.string() + ": damaged or truncated DICOM"), std::string::npos) << e;
    EXPECT_NE(e.find("is a sequence delimiter with a non-zero length"), std::string::npos) << e;
}

TEST(ScanFileHostile, JpegFrameHeadersMustAgreeWithTheDicomHeader) {
    // A lossless JPEG stream whose frame header declares 80-bit samples in a 16-bit file: GDCM's
    // JPEG codec printed "Must downscale data from 80 bits to 16" and dereferenced null.
    test::ScratchDir dir("dicom-jpeg-sof");
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    auto stream = [](unsigned precision, unsigned size) {
        // SOI, SOF3 (lossless, Huffman) of one component, EOI.
        return std::string("\xff\xd8\xff\xc3\x00\x0b", 6) + char(precision) + char(0) + char(size) +
               char(0) + char(size) + std::string("\x01\x01\x11\x00\xff\xd9", 6);
    };
    auto pixels = [&](const std::string& jpeg) {
        std::string item = jpeg;
        if (item.size() % 2)
            item += '\0';
        return std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
               std::string("\xfe\xff\x00\xe0", 4) + le32(0) + std::string("\xfe\xff\x00\xe0", 4) +
               le32(uint32_t(item.size())) + item + std::string("\xfe\xff\xdd\xe0", 4) + le32(0);
    };
    const std::string geometry = std::string("\x20\x00\x32\x00"
                                             "DS\x0c\x00"
                                             "0\\0\\1.500000",
                                             20) +
                                 std::string("\x20\x00\x37\x00"
                                             "DS\x0c\x00"
                                             "1\\0\\0\\0\\1\\0",
                                             20);
    const struct {
        unsigned precision, size;
        std::string expect;
    } cases[] = {{80, 2, "declares 80-bit samples; the file allocates 16"},
                 {16, 3, "is 3x3; the file's image is 2x2"}};
    int i = 0;
    for (const auto& c : cases) {
        const fs::path p = dir / ("IM" + std::to_string(i++));
        writeFile(
            p, smallDicom("1.2.840.10008.1.2.4.70", geometry, pixels(stream(c.precision, c.size))));
        const std::string e = readError(p);
        EXPECT_NE(e.find(p.string() + ": the JPEG stream in fragment 1 "), std::string::npos) << e;
        EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    }
}

TEST(ScanFileHostile, DamagedJpegStreamsPrintOnlyTheReadersLine) {
    // A lossless JPEG stream with a valid frame header and nothing after it: GDCM's libjpeg
    // printed its own lines on stderr before the reader's error.
    test::ScratchDir dir("dicom-jpeg-damaged");
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    const std::string jpeg = std::string("\xff\xd8\xff\xc3\x00\x0b\x10\x00\x02\x00\x02\x01\x01"
                                         "\x11\x00\xff\xda\x00\x08\x01\x01\x00\x01\x00\x00\x12\x34",
                                         27) +
                             std::string("\xff\xd9\x00", 3);
    const std::string pixels = std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
                               std::string("\xfe\xff\x00\xe0", 4) + le32(0) +
                               std::string("\xfe\xff\x00\xe0", 4) + le32(uint32_t(jpeg.size())) +
                               jpeg + std::string("\xfe\xff\xdd\xe0", 4) + le32(0);
    const std::string geometry = std::string("\x20\x00\x32\x00"
                                             "DS\x0c\x00"
                                             "0\\0\\1.500000",
                                             20) +
                                 std::string("\x20\x00\x37\x00"
                                             "DS\x0c\x00"
                                             "1\\0\\0\\0\\1\\0",
                                             20);
    const fs::path p = dir / "IM0";
    writeFile(p, smallDicom("1.2.840.10008.1.2.4.70", geometry, pixels));
    testing::internal::CaptureStderr();
    const std::string e = readError(p);
    const std::string printed = testing::internal::GetCapturedStderr();
    EXPECT_NE(e.find(p.string() + ": pixel data cannot be"), std::string::npos) << e;
    EXPECT_EQ(printed, "");
}

TEST(ScanFileHostile, Jpeg2000SegmentsMustLieInsideTheirCodestream) {
    // A JPEG 2000 codestream whose COD segment declares 3 bytes of body: GDCM's walk of the main
    // header read ten bytes of it, and a segment declaring more than the codestream holds sent
    // that walk past its buffer (a read overflow found by FuzzDicom).
    test::ScratchDir dir("dicom-j2k");
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    auto pixels = [&](std::string stream) {
        if (stream.size() % 2)
            stream += '\0';
        return std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
               std::string("\xfe\xff\x00\xe0", 4) + le32(0) + std::string("\xfe\xff\x00\xe0", 4) +
               le32(uint32_t(stream.size())) + stream + std::string("\xfe\xff\xdd\xe0", 4) +
               le32(0);
    };
    const std::string geometry = std::string("\x20\x00\x32\x00"
                                             "DS\x0c\x00"
                                             "0\\0\\1.500000",
                                             20) +
                                 std::string("\x20\x00\x37\x00"
                                             "DS\x0c\x00"
                                             "1\\0\\0\\0\\1\\0",
                                             20);
    const struct {
        std::string stream, expect;
    } cases[] = {
        // SOC, then a SIZ segment declaring 0x4000 bytes in a stream of a dozen.
        {std::string("\xff\x4f\xff\x51\x40\x00\x00\x00\x00\x00\x00\x02", 12),
         "marker segment FF51 at byte 2 runs past its end"},
        // SOC, then a COD segment of 3 bytes of body, then SOD.
        {std::string("\xff\x4f\xff\x52\x00\x05\x00\x00\x00\xff\x93", 11),
         "marker segment FF52 at byte 2 runs past its end"},
        // SOC, then a SIZ segment of a 12048x16 image of one 16-bit component, then SOD: GDCM
        // copied the decoded rows into the 2x2 image's buffer by their own width.
        {std::string("\xff\x4f\xff\x51\x00\x29\x00\x00"
                     "\x00\x00\x2f\x10\x00\x00\x00\x10\x00\x00\x00\x00\x00\x00\x00\x00"
                     "\x00\x00\x00\x10\x00\x00\x00\x10\x00\x00\x00\x00\x00\x00\x00\x00"
                     "\x00\x01\x0f\x01\x01\xff\x93",
                     47),
         "is 12048x16; the file's image is 2x2"},
    };
    int i = 0;
    for (const auto& c : cases) {
        const fs::path p = dir / ("IM" + std::to_string(i++));
        writeFile(p, smallDicom("1.2.840.10008.1.2.4.90", geometry, pixels(c.stream)));
        const std::string e = readError(p);
        EXPECT_NE(e.find(p.string() + ": the JPEG 2000 codestream of frame 1"), std::string::npos)
            << e;
        EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    }
}

TEST(ScanFileHostile, JpegHeadersAndPixelModuleValuesMustBeWellFormed) {
    // Two more that reached GDCM's assertions while it read the file (FuzzDicom): bytes between
    // a JPEG header's markers (libjpeg warns, and GDCM asserts on any warning there), and a
    // Samples per Pixel of five values whose first is 0 (GDCM's pixel format asserts).
    test::ScratchDir dir("dicom-jpeg-header");
    auto le16 = [](unsigned v) { return std::string{char(v & 255), char(v >> 8)}; };
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    auto pixels = [&](std::string jpeg) {
        if (jpeg.size() % 2)
            jpeg += '\0';
        return std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
               std::string("\xfe\xff\x00\xe0", 4) + le32(0) + std::string("\xfe\xff\x00\xe0", 4) +
               le32(uint32_t(jpeg.size())) + jpeg + std::string("\xfe\xff\xdd\xe0", 4) + le32(0);
    };
    const std::string sof = std::string("\xff\xc3\x00\x0b\x10\x00\x02\x00\x02\x01\x01\x11\x00", 13);
    const std::string sos = std::string("\xff\xda\x00\x08\x01\x01\x00\x01\x00\x00", 10);
    const std::string geometry = std::string("\x20\x00\x32\x00"
                                             "DS\x0c\x00"
                                             "0\\0\\1.500000",
                                             20) +
                                 std::string("\x20\x00\x37\x00"
                                             "DS\x0c\x00"
                                             "1\\0\\0\\0\\1\\0",
                                             20);
    const fs::path between = dir / "between";
    writeFile(between,
              smallDicom("1.2.840.10008.1.2.4.70", geometry,
                         pixels("\xff\xd8" + sof + std::string("\x12\x34", 2) + sos + "\xff\xd9")));
    std::string e = readError(between);
    EXPECT_NE(e.find(between.string() + ": the JPEG stream in fragment 1 has bytes between its "
                                        "markers at byte 15"),
              std::string::npos)
        << e;
    // Samples per Pixel (0028,0002) with five values, before the rest of the pixel module.
    const fs::path samples = dir / "samples";
    writeFile(samples, smallDicom("1.2.840.10008.1.2.1",
                                  geometry + std::string("\x28\x00\x02\x00US", 6) + le16(10) +
                                      std::string("\0\0\0\0\0\0\x02\0\x01\0", 10),
                                  std::string("\xe0\x7f\x10\x00OW\0\0\x08\x00\x00\x00", 12) +
                                      std::string(8, '\x01')));
    e = readError(samples);
    EXPECT_NE(e.find("(0028,0002) is not one unsigned short (10 bytes)"), std::string::npos) << e;
}

TEST(ScanFileHostile, RleHeadersMustDescribeTheirFragment) {
    // An RLE fragment whose header claims 16,646,146 segments: GDCM's RLE codec followed the
    // count past the 64-byte header while it read the file (FuzzDicom).
    test::ScratchDir dir("dicom-rle");
    auto le32 = [](uint32_t v) {
        return std::string{char(v & 255), char((v >> 8) & 255), char((v >> 16) & 255),
                           char(v >> 24)};
    };
    auto rle = [&](uint32_t segments, uint32_t second) {
        std::string header = le32(segments) + le32(64) + le32(second);
        header += std::string(64 - header.size(), '\0');
        const std::string fragment = header + std::string(16, '\0');
        return std::string("\xe0\x7f\x10\x00OB\0\0", 8) + le32(0xffffffffu) +
               std::string("\xfe\xff\x00\xe0", 4) + le32(0) + std::string("\xfe\xff\x00\xe0", 4) +
               le32(uint32_t(fragment.size())) + fragment + std::string("\xfe\xff\xdd\xe0", 4) +
               le32(0);
    };
    const std::string geometry = std::string("\x20\x00\x32\x00"
                                             "DS\x0c\x00"
                                             "0\\0\\1.500000",
                                             20) +
                                 std::string("\x20\x00\x37\x00"
                                             "DS\x0c\x00"
                                             "1\\0\\0\\0\\1\\0",
                                             20);
    const struct {
        uint32_t segments, second;
        std::string expect;
    } cases[] = {{16646146, 72, "gives 16646146 segments where the image has 2 bytes per pixel"},
                 {2, 300, "segment 2 starts at byte 300 of 80"}};
    int i = 0;
    for (const auto& c : cases) {
        const fs::path p = dir / ("IM" + std::to_string(i++));
        writeFile(p, smallDicom("1.2.840.10008.1.2.5", geometry, rle(c.segments, c.second)));
        const std::string e = readError(p);
        EXPECT_NE(e.find(p.string() + ": the RLE header of fragment 1"), std::string::npos) << e;
        EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    }
}
