#include <scanvdb/io/RawReader.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>

#include <cstdint>
#include <cstring>
#include <filesystem>

namespace scanvdb::io {

namespace {

std::size_t bytesPerSample(SampleType type) {
    switch (type) {
    case SampleType::UInt8:
        return 1;
    case SampleType::UInt16:
    case SampleType::Int16:
        return 2;
    case SampleType::Float:
        return 4;
    default:
        return 0;
    }
}

bool hostIsLittle() {
    const uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

template <typename T> void convertSamples(const char* bytes, std::size_t n, bool swap, float* out) {
    for (std::size_t i = 0; i < n; ++i) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, bytes + i * sizeof(T), sizeof(T));
        if (swap)
            for (std::size_t l = 0, r = sizeof(T) - 1; l < r; ++l, --r)
                std::swap(b[l], b[r]);
        T v;
        std::memcpy(&v, b, sizeof(T));
        out[i] = float(v);
    }
}

} // namespace

bool isRawType(SampleType type) {
    return type == SampleType::UInt8 || type == SampleType::UInt16 || type == SampleType::Int16 ||
           type == SampleType::Float;
}

RawReader::RawReader(const std::string& path, const RawLayout& layout, std::string format)
    : mPath(path), mLayout(layout) {
    core::requireReadable(path);
    if (layout.nx <= 0 || layout.ny <= 0 || layout.nz <= 0)
        throw Error(path, "raw dimensions must be positive");
    const std::size_t bps = bytesPerSample(layout.type);
    if (bps == 0)
        throw Error(path, "unsupported raw sample type");
    std::error_code ec;
    const std::uintmax_t actual = std::filesystem::file_size(path, ec);
    if (ec)
        throw Error(path, "cannot read file size: " + ec.message());
    if (layout.headerBytes >= actual)
        throw ParameterError("headerBytes",
                             "a header of " + std::to_string(layout.headerBytes) +
                                 " bytes leaves no samples in a file of " + std::to_string(actual) +
                                 " bytes",
                             path);
    // Dimensions are at most 1e6 each (the CLI's bound), so the product fits in 64 bits only
    // when checked: compare in long double first.
    const long double samples = (long double)layout.nx * layout.ny * layout.nz * bps;
    if (samples > (long double)(actual - layout.headerBytes))
        throw Error(path, "file has " + std::to_string(actual) + " bytes, but " +
                              std::to_string(layout.nx) + "x" + std::to_string(layout.ny) + "x" +
                              std::to_string(layout.nz) + " " + kSampleTypeNames.name(layout.type) +
                              " samples after a " + std::to_string(layout.headerBytes) +
                              "-byte header need more");
    const std::uintmax_t expected =
        layout.headerBytes + std::uintmax_t(layout.nx) * layout.ny * layout.nz * bps;
    if (actual != expected)
        throw Error(path, "file has " + std::to_string(actual) + " bytes, but " +
                              std::to_string(layout.nx) + "x" + std::to_string(layout.ny) + "x" +
                              std::to_string(layout.nz) + " " + kSampleTypeNames.name(layout.type) +
                              " samples after a " + std::to_string(layout.headerBytes) +
                              "-byte header need " + std::to_string(expected));
    mFile.open(path, std::ios::binary);
    if (!mFile)
        throw Error(path, "cannot be opened for reading");
    mInfo.nx = layout.nx;
    mInfo.ny = layout.ny;
    mInfo.nz = layout.nz;
    mInfo.type = layout.type;
    mInfo.format = std::move(format);
    mInfo.description = std::to_string(layout.nx) + "x" + std::to_string(layout.ny) + "x" +
                        std::to_string(layout.nz) + " " + kSampleTypeNames.name(layout.type) + " " +
                        (layout.endian == Endian::Little ? "little" : "big") + "-endian";
}

void RawReader::readSlices(int k0, int count, float* out) {
    const std::size_t bps = bytesPerSample(mLayout.type);
    const std::size_t n = mInfo.sliceVoxels() * std::size_t(count);
    mBytes.resize(n * bps);
    mFile.clear();
    mFile.seekg(std::streamoff(mLayout.headerBytes + std::size_t(k0) * mInfo.sliceVoxels() * bps));
    mFile.read(mBytes.data(), std::streamsize(mBytes.size()));
    if (!mFile)
        throw Error(mPath, "cannot read slices " + std::to_string(k0) + "-" +
                               std::to_string(k0 + count - 1) + " (file changed while reading?)");
    const bool swap = (mLayout.endian == Endian::Little) != hostIsLittle();
    switch (mLayout.type) {
    case SampleType::UInt8:
        convertSamples<uint8_t>(mBytes.data(), n, false, out);
        break;
    case SampleType::UInt16:
        convertSamples<uint16_t>(mBytes.data(), n, swap, out);
        break;
    case SampleType::Int16:
        convertSamples<int16_t>(mBytes.data(), n, swap, out);
        break;
    case SampleType::Float:
        convertSamples<float>(mBytes.data(), n, swap, out);
        break;
    default:
        break;
    }
}

RawLayout readDenHeader(const std::string& path) {
    core::requireReadable(path);
    std::ifstream in(path, std::ios::binary);
    unsigned char header[62];
    if (!in.read(reinterpret_cast<char*>(header), sizeof(header)))
        throw Error(path, "too short for a .den header (62 bytes)");
    // The version field is 1; byte-swapped it reads 0x0100 and tells the file's byte order.
    const uint16_t little = uint16_t(header[0] | (header[1] << 8));
    bool swapToLittle;
    if (little == 1)
        swapToLittle = false;
    else if (little == 0x0100)
        swapToLittle = true;
    else
        throw Error(path, "not a VolPack .den density file (bad version field)");
    auto i16 = [&](int index) {
        const unsigned char* p = header + 2 * index;
        return int16_t(swapToLittle ? (p[0] << 8) | p[1] : p[0] | (p[1] << 8));
    };
    const unsigned char* c = header + 58;
    const uint32_t count =
        swapToLittle ? uint32_t(c[0]) << 24 | uint32_t(c[1]) << 16 | uint32_t(c[2]) << 8 | c[3]
                     : uint32_t(c[3]) << 24 | uint32_t(c[2]) << 16 | uint32_t(c[1]) << 8 | c[0];
    // Fields: version, orig_min/max/len, extr_min/max/len, map_min/max, map_len (25..27).
    RawLayout layout;
    layout.nx = i16(25);
    layout.ny = i16(26);
    layout.nz = i16(27);
    layout.type = SampleType::UInt8;
    layout.headerBytes = sizeof(header);
    if (layout.nx <= 0 || layout.ny <= 0 || layout.nz <= 0 ||
        std::uint64_t(layout.nx) * layout.ny * layout.nz != count)
        throw Error(path, "inconsistent .den header: dimensions " + std::to_string(layout.nx) +
                              "x" + std::to_string(layout.ny) + "x" + std::to_string(layout.nz) +
                              " but " + std::to_string(count) + " voxels");
    return layout;
}

} // namespace scanvdb::io
