#include <scanvdb/io/DicomStructure.h>

#include <scanvdb/core/Error.h>

#include <gdcmDict.h>
#include <gdcmDicts.h>
#include <gdcmGlobal.h>
#include <gdcmTag.h>
#include <gdcmVR.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace scanvdb::io {

namespace {

constexpr uint32_t kUndefined = 0xffffffffu;

class Walker {
public:
    explicit Walker(const std::string& path)
        : mPath(path), mIn(path, std::ios::binary), mSize(std::filesystem::file_size(path)) {
        if (!mIn)
            throw Error(path, "cannot be opened");
    }

    DicomStructure run() {
        DicomStructure out;
        uint64_t pos = 132;
        // File meta group: always explicit VR little endian.
        while (pos + 8 <= mSize) {
            const uint16_t group = u16(pos, false);
            if (group != 0x0002)
                break;
            const uint16_t element = u16(pos + 2, false);
            uint64_t valuePos = 0;
            std::string vr;
            const uint32_t len = header(pos, group, element, true, false, valuePos, vr);
            if (len == kUndefined)
                fail(pos, "has an undefined length in the file meta group");
            need(valuePos, len, group, element);
            if (element == 0x0010)
                out.transferSyntax = text(valuePos, len);
            pos = valuePos + len;
        }
        const std::string& ts = out.transferSyntax;
        mJpeg2000 = ts == "1.2.840.10008.1.2.4.90" || ts == "1.2.840.10008.1.2.4.91";
        mRle = ts == "1.2.840.10008.1.2.5";
        mJpeg = ts == "1.2.840.10008.1.2.4.50" || ts == "1.2.840.10008.1.2.4.51" ||
                ts == "1.2.840.10008.1.2.4.57" || ts == "1.2.840.10008.1.2.4.70" ||
                ts == "1.2.840.10008.1.2.4.80" || ts == "1.2.840.10008.1.2.4.81";
        if (ts == "1.2.840.10008.1.2.1.99")
            return out; // deflated: GDCM inflates and checks
        mExplicit = ts != "1.2.840.10008.1.2";
        mBig = ts == "1.2.840.10008.1.2.2";
        out.hasPixelData = dataset(pos, mSize, false, 0);
        out.pixelBytes = mPixelBytes;
        out.pixelItems = mPixelItems;
        out.encapsulated = mEncapsulated;
        return out;
    }

private:
    [[noreturn]] void fail(uint64_t pos, const std::string& what) {
        throw Error(mPath, "damaged or truncated DICOM: the element at byte " +
                               std::to_string(pos) + " " + what);
    }

    void read(uint64_t pos, char* buf, std::size_t n) {
        if (pos + n > mSize)
            fail(pos, "runs past the end of the file (" + std::to_string(mSize) + " bytes)");
        mIn.seekg(std::streamoff(pos));
        mIn.read(buf, std::streamsize(n));
        if (!mIn)
            throw Error(mPath, "read error at byte " + std::to_string(pos));
    }
    uint16_t u16(uint64_t pos, bool big) {
        unsigned char b[2];
        read(pos, reinterpret_cast<char*>(b), 2);
        return big ? uint16_t(b[0] << 8 | b[1]) : uint16_t(b[1] << 8 | b[0]);
    }
    uint32_t u32(uint64_t pos, bool big) {
        unsigned char b[4];
        read(pos, reinterpret_cast<char*>(b), 4);
        return big ? uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | b[3]
                   : uint32_t(b[3]) << 24 | uint32_t(b[2]) << 16 | uint32_t(b[1]) << 8 | b[0];
    }
    std::string text(uint64_t pos, uint32_t len) {
        if (len > 256)
            fail(pos, "holds an implausible transfer syntax");
        std::string s(len, '\0');
        read(pos, s.data(), len);
        while (!s.empty() && (s.back() == '\0' || s.back() == ' '))
            s.pop_back();
        return s;
    }
    void need(uint64_t pos, uint64_t len, uint16_t group, uint16_t element) {
        if (pos + len > mSize) {
            char tag[16];
            std::snprintf(tag, sizeof(tag), "(%04X,%04X)", group, element);
            fail(pos, std::string(tag) + " needs " + std::to_string(len) +
                          " bytes, the file ends after " + std::to_string(mSize - pos));
        }
    }

    /// Reads the VR and length of the element (@a group, @a element) at @a pos; returns the
    /// length, sets valuePos and (explicit VR) the VR, else leaves it empty.
    uint32_t header(uint64_t pos, uint16_t group, uint16_t element, bool explicitVr, bool big,
                    uint64_t& valuePos, std::string& vrName) {
        vrName.clear();
        if (!explicitVr) {
            valuePos = pos + 8;
            return u32(pos + 4, big);
        }
        char vr[2];
        read(pos + 4, vr, 2);
        vrName.assign(vr, 2);
        static const char* kLong[] = {"OB", "OW", "OF", "SQ", "UT", "UN", "OD",
                                      "OL", "OV", "UC", "UR", "SV", "UV"};
        for (const char* l : kLong)
            if (vr[0] == l[0] && vr[1] == l[1]) {
                checkVr(pos, group, element, vrName);
                valuePos = pos + 12;
                return u32(pos + 8, big);
            }
        // Any other pair of letters sends GDCM down a guessing path that asserts.
        static const char* kShort[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT",
                                       "FL", "FD", "IS", "LO", "LT", "PN", "SH",
                                       "SL", "SS", "ST", "TM", "UI", "UL", "US"};
        if (std::none_of(std::begin(kShort), std::end(kShort),
                         [&](const char* s) { return vr[0] == s[0] && vr[1] == s[1]; }))
            fail(pos, "has no valid value representation");
        checkVr(pos, group, element, vrName);
        valuePos = pos + 8;
        return u16(pos + 6, big);
    }

    /// GDCM reads the image's geometry (position, orientation, spacing, sizes) into typed
    /// attributes that assert the element's VR is compatible with the standard's: a public
    /// element whose explicit VR contradicts the data dictionary is refused here instead.
    void checkVr(uint64_t pos, uint16_t group, uint16_t element, const std::string& vr) {
        if (group % 2 == 1 || group == 0xfffe)
            return; // private elements and items have no dictionary VR
        const gdcm::Dict& dict = gdcm::Global::GetInstance().GetDicts().GetPublicDict();
        const gdcm::VR expected = dict.GetDictEntry(gdcm::Tag(group, element)).GetVR();
        const gdcm::VR found = gdcm::VR::GetVRType(vr.c_str());
        if (expected == gdcm::VR::INVALID || expected.Compatible(found))
            return;
        char tag[16];
        std::snprintf(tag, sizeof(tag), "(%04X,%04X)", group, element);
        fail(pos, std::string(tag) + " has the value representation " + vr +
                      ", where the DICOM dictionary gives " + gdcm::VR::GetVRString(expected));
    }

    /// Elements from @a pos to @a end (or, inside an undefined-length item, to its delimiter).
    /// Returns whether a pixel data element was seen (top level only). Sets mPos to the end.
    bool dataset(uint64_t pos, uint64_t end, bool untilDelimiter, int depth) {
        if (depth > 32)
            fail(pos, "nests sequences too deeply");
        bool pixels = false;
        while (pos < end) {
            if (!untilDelimiter && pos + 4 > end)
                fail(pos, "is cut short");
            const uint16_t group = u16(pos, mBig), element = u16(pos + 2, mBig);
            if (group == 0xfffe) {
                if (element == 0xe00d && untilDelimiter) {
                    if (u32(pos + 4, mBig) != 0)
                        fail(pos, "is an item delimiter with a non-zero length");
                    mPos = pos + 8;
                    return pixels;
                }
                fail(pos, "is a misplaced item tag");
            }
            uint64_t valuePos = 0;
            std::string vr;
            const uint32_t len = header(pos, group, element, mExplicit, mBig, valuePos, vr);
            const bool pixelTag = group == 0x7fe0 && element == 0x0010;
            const bool pixelData = pixelTag && depth == 0;
            pixels = pixels || pixelData;
            if (len == kUndefined) {
                const int before = mItems;
                // An undefined-length UN is a sequence in implicit VR (GDCM reads it so).
                const bool wasExplicit = mExplicit;
                mExplicit = mExplicit && vr != "UN";
                pos = items(valuePos, depth + 1, pixelTag);
                mExplicit = wasExplicit;
                if (pixelData) {
                    mEncapsulated = true;
                    mPixelItems = mItems - before;
                    jpeg2000Frames();
                }
            } else {
                if (pixelData)
                    mPixelBytes = len;
                need(valuePos, len, group, element);
                if (valuePos + len > end)
                    fail(pos, "runs past the end of its item");
                if (depth == 0 && group == 0x0008 && element == 0x0010)
                    recognitionCode(pos, valuePos, len);
                if (depth == 0 && group == 0x0028 && element <= 0x0103 &&
                    (element == 0x0002 || element == 0x0010 || element == 0x0011 ||
                     element >= 0x0100))
                    imagePixelValue(pos, element, valuePos, len, vr);
                // GDCM parses the items of a sequence and allocates each element they hold by
                // its declared length: they are walked too (in implicit VR, a value that
                // starts with an item tag is a sequence to GDCM).
                if (vr == "SQ" || (vr.empty() && len >= 8 && u16(valuePos, mBig) == 0xfffe &&
                                   u16(valuePos + 2, mBig) == 0xe000))
                    sequence(valuePos, valuePos + len, depth + 1);
                pos = valuePos + len;
            }
        }
        if (untilDelimiter)
            fail(pos, "ends before its item delimiter");
        mPos = pos;
        return pixels;
    }

    /// Samples per Pixel, Rows, Columns, Bits Allocated/Stored, High Bit, Pixel Representation:
    /// GDCM reads the first value of each into its pixel format, which asserts on a Samples per
    /// Pixel other than 1, 3 or 4; each must be one unsigned short.
    void imagePixelValue(uint64_t pos, uint16_t element, uint64_t valuePos, uint32_t len,
                         const std::string& vr) {
        char tag[16];
        std::snprintf(tag, sizeof(tag), "(0028,%04X)", element);
        if (len != 2 || (!vr.empty() && vr != "US"))
            fail(pos, std::string(tag) + " is not one unsigned short (" + std::to_string(len) +
                          " bytes)");
        const int v = u16(valuePos, mBig);
        if (element == 0x0002 && v != 1 && v != 3 && v != 4)
            fail(pos, std::string(tag) + " gives " + std::to_string(v) +
                          " samples per pixel (DICOM allows 1, 3 or 4)");
        if (element == 0x0002)
            mSamplesPerPixel = v;
        else if (element == 0x0010)
            mRows = v;
        else if (element == 0x0011)
            mColumns = v;
        else if (element == 0x0100)
            mBitsAllocated = v;
    }

    /// The retired Recognition Code (0008,0010) of ACR-NEMA files: GDCM asserts that it says
    /// so when it is present.
    void recognitionCode(uint64_t pos, uint64_t valuePos, uint32_t len) {
        std::string code(std::min<uint32_t>(len, 16), '\0');
        read(valuePos, code.data(), code.size());
        if (code.rfind("ACR-NEMA", 0) != 0 && code.rfind("ACRNEMA", 0) != 0)
            fail(pos, "(0008,0010) is a recognition code other than ACR-NEMA");
    }

    /// The items of an undefined-length sequence or of encapsulated pixel data (@a fragments),
    /// up to the sequence delimiter; returns the position after it.
    uint64_t items(uint64_t pos, int depth, bool fragments) {
        int fragment = 0; // the first item of pixel data is its offset table
        for (;;) {
            const uint16_t group = u16(pos, mBig), element = u16(pos + 2, mBig);
            const uint32_t len = u32(pos + 4, mBig);
            if (group != 0xfffe)
                fail(pos, "is not an item of its sequence");
            if (element == 0xe0dd) {
                // GDCM reads a delimiter's length as a fragment's and allocates it.
                if (len != 0)
                    fail(pos, "is a sequence delimiter with a non-zero length");
                return pos + 8;
            }
            if (element != 0xe000)
                fail(pos, "is not an item of its sequence");
            ++mItems;
            if (len == kUndefined) {
                dataset(pos + 8, mSize, true, depth);
                pos = mPos;
            } else {
                need(pos + 8, len, group, element);
                if (!fragments)
                    dataset(pos + 8, pos + 8 + len, false, depth);
                else if (mJpeg && depth == 1 && fragment > 0)
                    jpegFrameHeader(pos + 8, len, fragment);
                else if (mJpeg2000 && depth == 1 && fragment > 0)
                    mJ2kFragments.emplace_back(pos + 8, len);
                else if (mRle && depth == 1 && fragment > 0)
                    rleHeader(pos + 8, len, fragment);
                if (fragments)
                    ++fragment;
                pos = pos + 8 + len;
            }
        }
    }

    /// The header of a JPEG or JPEG-LS stream starting a fragment, up to its first scan, must be
    /// well formed and its frame header (SOF) must agree with the DICOM header. GDCM's JPEG
    /// codecs parse the header while GDCM reads the file and assert, or dereference null, on a
    /// stream that declares more bits per sample than the file allocates, and on any warning
    /// libjpeg gives while reading a header (bytes between markers, a header cut short, an
    /// unknown JFIF version). A fragment that does not start a stream (a frame's
    /// continuation) is not looked into.
    void jpegFrameHeader(uint64_t pos, uint32_t len, int fragment) {
        const uint64_t end = pos + len;
        unsigned char b[12];
        if (len < 4)
            return;
        read(pos, reinterpret_cast<char*>(b), 2);
        if (b[0] != 0xff || b[1] != 0xd8)
            return;
        const std::string where = "the JPEG stream in fragment " + std::to_string(fragment);
        bool frame = false;
        for (uint64_t at = pos + 2;;) {
            if (at + 4 > end)
                throw Error(mPath, where + " ends inside its header");
            read(at, reinterpret_cast<char*>(b), 4);
            if (b[0] != 0xff)
                throw Error(mPath, where + " has bytes between its markers at byte " +
                                       std::to_string(at - pos));
            if (b[1] == 0xff) {
                ++at; // a fill byte
                continue;
            }
            const unsigned marker = b[1];
            const uint64_t length = uint64_t(b[2]) << 8 | b[3];
            if (marker == 0xd8 || marker == 0xd9 || marker == 0x01 ||
                (marker >= 0xd0 && marker <= 0xd7))
                throw Error(mPath, where + " has no scan");
            if (length < 2 || at + 2 + length > end)
                throw Error(mPath, where + " has a marker segment that runs past its end");
            const uint64_t body = at + 4;
            if (marker == 0xda) { // the first scan: the header is complete
                if (!frame)
                    throw Error(mPath, where + " has no frame header");
                return;
            }
            if (marker == 0xe0 && length >= 9) { // JFIF: libjpeg warns on a major version but 1
                read(body, reinterpret_cast<char*>(b), 7);
                if (std::memcmp(b, "JFIF\0", 5) == 0 && b[5] != 1)
                    throw Error(mPath, where + " has JFIF version " + std::to_string(b[5]));
            }
            // SOF0-15 but DHT, JPG and DAC; and JPEG-LS's SOF55.
            const bool sof = (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 &&
                              marker != 0xc8 && marker != 0xcc) ||
                             marker == 0xf7;
            if (sof) {
                if (frame)
                    throw Error(mPath, where + " has two frame headers");
                if (length < 8)
                    throw Error(mPath, where + " has a truncated frame header");
                read(at, reinterpret_cast<char*>(b), 10);
                const int precision = b[4], height = b[5] << 8 | b[6], width = b[7] << 8 | b[8];
                const int components = b[9];
                streamImage(where, precision, 2, width, height, components);
                frame = true;
            }
            at += 2 + length;
        }
    }

    /// RLE Lossless: each frame's fragment starts with a 64-byte header of a segment count and
    /// 15 segment offsets, which GDCM's RLE codec follows without bounds (a count of 16 million
    /// sent it reading past the header). The count must be 1 to 15 and, when the header says,
    /// one segment per byte of a pixel; the offsets must start at 64, increase, and lie inside
    /// the fragment.
    void rleHeader(uint64_t pos, uint32_t len, int fragment) {
        const std::string where = "the RLE header of fragment " + std::to_string(fragment);
        if (len < 64)
            throw Error(mPath, where + " is cut short (" + std::to_string(len) + " bytes)");
        uint32_t h[16];
        for (int i = 0; i < 16; ++i)
            h[i] = u32(pos + 4 * uint64_t(i), false); // RLE headers are little endian
        const uint32_t segments = h[0];
        const uint32_t expected = mSamplesPerPixel && mBitsAllocated
                                      ? uint32_t(mSamplesPerPixel * (mBitsAllocated / 8))
                                      : 0;
        if (segments < 1 || segments > 15 || (expected && segments != expected))
            throw Error(mPath, where + " gives " + std::to_string(segments) + " segments" +
                                   (expected ? " where the image has " + std::to_string(expected) +
                                                   " bytes per pixel"
                                             : std::string(" (1 to 15)")));
        for (uint32_t k = 1; k <= segments; ++k) {
            const bool ordered = k == 1 ? h[k] == 64 : h[k] > h[k - 1];
            if (!ordered || h[k] >= len)
                throw Error(mPath, where + ": segment " + std::to_string(k) + " starts at byte " +
                                       std::to_string(h[k]) + " of " + std::to_string(len));
        }
    }

    /// JPEG 2000: GDCM walks the main header of each frame's codestream (its marker segments,
    /// up to the first tile's data) while it reads the file, trusting every segment's length
    /// and reading ten bytes of a COD segment whatever its length: a segment that runs past the
    /// codestream made it read past its buffer. Each frame (the fragments from one that starts
    /// a codestream to the next) is walked the same way here first, with bounds.
    void jpeg2000Frames() {
        std::vector<std::string> frames;
        for (const auto& [pos, len] : mJ2kFragments) {
            std::string bytes(len, '\0');
            read(pos, bytes.data(), len);
            const bool starts = len >= 2 && uint8_t(bytes[0]) == 0xff && uint8_t(bytes[1]) == 0x4f;
            if (starts || frames.empty())
                frames.emplace_back();
            frames.back() += bytes;
        }
        mJ2kFragments.clear();
        for (std::size_t f = 0; f < frames.size(); ++f)
            jpeg2000Codestream(frames[f], f + 1);
    }

    void jpeg2000Codestream(const std::string& c, std::size_t frame) {
        const std::string where = "the JPEG 2000 codestream of frame " + std::to_string(frame);
        auto u16 = [&](std::size_t at) {
            return unsigned(uint8_t(c[at])) << 8 | uint8_t(c[at + 1]);
        };
        if (c.size() < 2 || u16(0) != 0xff4f)
            return; // not a codestream (GDCM's decoder refuses it on its own)
        for (std::size_t at = 0; at + 2 <= c.size();) {
            const unsigned marker = u16(at);
            at += 2;
            // Markers without a segment: SOC, SOD, EOC, EPH and the reserved FF30-FF3F.
            const bool bare = marker == 0xff4f || marker == 0xff93 || marker == 0xffd9 ||
                              marker == 0xff92 || (marker >= 0xff30 && marker <= 0xff3f);
            if (marker == 0xff93)
                return; // the first tile's data: GDCM's walk ends here
            if (bare)
                continue;
            if (at + 2 > c.size())
                return;
            const std::size_t length = u16(at);
            at += 2;
            if (length < 2)
                return; // GDCM stops there too
            const std::size_t body = length - 2;
            if (body > c.size() - at || (marker == 0xff52 && body < 10)) {
                char name[8];
                std::snprintf(name, sizeof(name), "%04X", marker);
                throw Error(mPath, where + ": marker segment " + name + " at byte " +
                                       std::to_string(at - 4) + " runs past its end");
            }
            if (marker == 0xff51)
                jpeg2000Size(c.substr(at, body), where);
            at += body;
        }
    }

    /// The image and tile size (SIZ) of a JPEG 2000 codestream must be the DICOM image's:
    /// GDCM copies the decoded components into the image's buffer by their own size (a
    /// codestream 12048 wide in a 16-wide image wrote past it).
    void jpeg2000Size(const std::string& b, const std::string& where) {
        auto u = [&](std::size_t at, int n) {
            uint32_t v = 0;
            for (int i = 0; i < n; ++i)
                v = v << 8 | uint8_t(b[at + std::size_t(i)]);
            return v;
        };
        if (b.size() < 36)
            throw Error(mPath, where + " has a truncated image size segment");
        const uint32_t width = u(2, 4) - std::min(u(2, 4), u(10, 4));
        const uint32_t height = u(6, 4) - std::min(u(6, 4), u(14, 4));
        const uint32_t components = u(34, 2);
        if (b.size() < 36 + 3 * std::size_t(components))
            throw Error(mPath, where + " has a truncated image size segment");
        streamImage(where, (uint8_t(b[36]) & 0x7f) + 1, 1, width, height, components);
        if (uint8_t(b[37]) != 1 || uint8_t(b[38]) != 1 || u(18, 4) == 0 || u(22, 4) == 0)
            throw Error(mPath, where + " has subsampled components or empty tiles");
    }

    /// What a compressed stream says of its image must be the DICOM header's (GDCM trusts the
    /// stream): precision from @a minPrecision to 16 bits and at most Bits Allocated, the
    /// image's size, one component.
    void streamImage(const std::string& where, int64_t precision, int64_t minPrecision,
                     int64_t width, int64_t height, int64_t components) {
        if (precision < minPrecision || precision > 16 ||
            (mBitsAllocated && precision > mBitsAllocated))
            throw Error(mPath, where + " declares " + std::to_string(precision) +
                                   "-bit samples; the file allocates " +
                                   std::to_string(mBitsAllocated));
        if ((mColumns && width != mColumns) || (mRows && height != mRows))
            throw Error(mPath, where + " is " + std::to_string(width) + "x" +
                                   std::to_string(height) + "; the file's image is " +
                                   std::to_string(mColumns) + "x" + std::to_string(mRows));
        if (components != 1)
            throw Error(mPath, where + " has " + std::to_string(components) +
                                   " components; scanvdb reads grey-scale images");
    }

    /// The items of a sequence of defined length, [@a pos, @a end).
    void sequence(uint64_t pos, uint64_t end, int depth) {
        while (pos < end) {
            if (pos + 8 > end || u16(pos, mBig) != 0xfffe || u16(pos + 2, mBig) != 0xe000)
                fail(pos, "is not an item of its sequence");
            const uint32_t len = u32(pos + 4, mBig);
            ++mItems;
            if (len == kUndefined) {
                dataset(pos + 8, end, true, depth);
                pos = mPos;
            } else {
                if (pos + 8 + len > end)
                    fail(pos, "runs past the end of its sequence");
                dataset(pos + 8, pos + 8 + len, false, depth);
                pos = pos + 8 + len;
            }
        }
    }

    std::string mPath;
    std::ifstream mIn;
    uint64_t mSize;
    bool mExplicit = true, mBig = false;
    bool mJpeg = false; ///< the transfer syntax is a JPEG or JPEG-LS one
    bool mJpeg2000 = false;
    bool mRle = false;
    int mSamplesPerPixel = 0; ///< as the header says; 0: not yet seen
    /// Position and length of each JPEG 2000 fragment of the pixel data (not its offset table).
    std::vector<std::pair<uint64_t, uint32_t>> mJ2kFragments;
    int mRows = 0, mColumns = 0, mBitsAllocated = 0; ///< as the header says; 0: not yet seen
    uint64_t mPos = 0;
    int mItems = 0; ///< items seen so far, at any depth
    uint64_t mPixelBytes = 0;
    int mPixelItems = 0;
    bool mEncapsulated = false;
};

} // namespace

DicomStructure checkDicomStructure(const std::string& path) {
    return Walker(path).run();
}

} // namespace scanvdb::io
