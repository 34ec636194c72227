#include <scanvdb/io/ImageFile.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/core/StderrCapture.h>

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace scanvdb::io {

namespace {

SampleType sampleTypeOf(const OIIO::TypeDesc& format) {
    switch (format.basetype) {
    case OIIO::TypeDesc::UINT8:
        return SampleType::UInt8;
    case OIIO::TypeDesc::UINT16:
        return SampleType::UInt16;
    case OIIO::TypeDesc::INT16:
        return SampleType::Int16;
    case OIIO::TypeDesc::UINT32:
        return SampleType::UInt32;
    case OIIO::TypeDesc::HALF:
        return SampleType::Half;
    default:
        return SampleType::Float;
    }
}

/// The OIIO type samples are read in: the stored one for integers (so values stay exact and
/// no normalisation happens), float for everything else.
OIIO::TypeDesc readFormatOf(SampleType type) {
    switch (type) {
    case SampleType::UInt8:
        return OIIO::TypeDesc::UINT8;
    case SampleType::UInt16:
        return OIIO::TypeDesc::UINT16;
    case SampleType::Int16:
        return OIIO::TypeDesc::INT16;
    case SampleType::UInt32:
        return OIIO::TypeDesc::UINT32;
    default:
        return OIIO::TypeDesc::FLOAT;
    }
}

/// @a pixels pixels of @a stride interleaved samples each to @a Out: their luma (floats
/// only), or each sample to a plane of its own (planes @a pixels samples apart).
template <typename T, typename Out>
void convertRows(const unsigned char* raw, std::size_t pixels, int stride, bool luma, Out* out) {
    const T* src = reinterpret_cast<const T*>(raw);
    if constexpr (std::is_same_v<Out, float>) {
        if (luma) {
            for (std::size_t p = 0; p < pixels; ++p) {
                const T* px = src + p * stride;
                out[p] =
                    float(0.2126 * double(px[0]) + 0.7152 * double(px[1]) + 0.0722 * double(px[2]));
            }
            return;
        }
    }
    for (int c = 0; c < stride; ++c) {
        Out* plane = out + std::size_t(c) * pixels;
        for (std::size_t p = 0; p < pixels; ++p)
            plane[p] = Out(src[p * stride + c]);
    }
}

/// A PNG's header may claim any size up to 2^31-1 pixels square, and a reader that believes
/// it allocates rows for it before the missing data shows (a 74-byte file claiming 10^6 x
/// 10^6 pixels cost 5 GB and 14 s): a PNG whose decoded samples its file cannot hold is
/// refused before anything is allocated. The bound is sound for PNG only: its samples are one
/// zlib stream inside the file, and deflate expands at most 1032:1 (a 258-byte match in two
/// bits), so the samples' bytes (filter bytes left out) are at most about 1032 times the
/// file's. Other formats OIIO reads have no such bound: JPEG's end-of-band runs, zstd's and
/// RLE's runs, TIFF's and EXR's absent or shared blocks make few bytes stand for any number of
/// pixels; their sizes are bounded by the memory check of the reader that allocates (mosaic).
void checkPngClaim(const std::string& path) {
    unsigned char h[33];
    std::ifstream in(path, std::ios::binary);
    if (!in.read(reinterpret_cast<char*>(h), sizeof(h)) ||
        std::memcmp(h, "\x89PNG\r\n\x1a\n", 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0)
        return; // not a PNG (or too short for one): OIIO says what it is
    auto be32 = [&](int at) {
        return uint32_t(h[at]) << 24 | uint32_t(h[at + 1]) << 16 | uint32_t(h[at + 2]) << 8 |
               uint32_t(h[at + 3]);
    };
    const uint32_t width = be32(16), height = be32(20);
    const int depth = h[24], colour = h[25];
    int samples = 0; // per pixel, as stored (a palette image stores one index)
    switch (colour) {
    case 0:
    case 3:
        samples = 1;
        break;
    case 2:
        samples = 3;
        break;
    case 4:
        samples = 2;
        break;
    case 6:
        samples = 4;
        break;
    default:
        return; // libpng refuses it
    }
    std::error_code ec;
    const std::uintmax_t fileBytes = std::filesystem::file_size(path, ec);
    if (ec)
        return;
    // Interlaced or not, the rows hold at least every pixel's bits, packed.
    const long double stored = (long double)width * height * samples * depth / 8;
    const long double most = 1100.0L * (long double)fileBytes + 4096.0L;
    if (stored > most)
        throw Error(path, "is a PNG of " + std::to_string(width) + "x" + std::to_string(height) +
                              " pixels: their " + std::to_string(uint64_t(stored)) +
                              " bytes cannot come from a file of " + std::to_string(fileBytes) +
                              " bytes (deflate expands at most 1032 times)");
}

} // namespace

struct ImageFile::Impl {
    std::unique_ptr<OIIO::ImageInput> input;
    int channel = 0; ///< first channel read when not luma
    int count = 1;   ///< channels read from it when not luma
    bool luma = false;
    /// The rows decoded, interleaved, in the stored type: freed with the file, since a
    /// buffer kept per thread stays allocated for the rest of the process.
    std::vector<unsigned char> scratch;
};

ImageFile::ImageFile(const std::string& path, ChannelChoice channel)
    : mImpl(std::make_unique<Impl>()), mPath(path) {
    core::requireReadable(path);
    checkPngClaim(path);
    core::StderrCapture capture;
    mImpl->input = OIIO::ImageInput::open(path);
    if (!mImpl->input) {
        capture.failed();
        throw Error(path, "cannot read as an image: " + core::firstLine(OIIO::geterror()));
    }
    if (mImpl->input->has_error()) {
        capture.failed();
        const std::string why = core::firstLine(mImpl->input->geterror());
        throw Error(path, "cannot read as an image: " + why);
    }
    const OIIO::ImageSpec& spec = mImpl->input->spec();
    mWidth = spec.width;
    mHeight = spec.height;
    mType = sampleTypeOf(spec.format);
    if (mWidth <= 0 || mHeight <= 0 || spec.depth > 1)
        throw Error(path, "is not a 2D image");

    const int n = spec.nchannels;
    auto need = [&](int c, const char* name) {
        if (c >= n)
            throw Error(path, std::string("has no channel ") + name + " (it has " +
                                  std::to_string(n) + ")");
        mImpl->channel = c;
    };
    switch (channel) {
    case ChannelChoice::Auto:
        // The only channel of a gray image (or gray+alpha); luma of colour images.
        if (n >= 3)
            mImpl->luma = true;
        break;
    case ChannelChoice::R:
        need(0, "r");
        break;
    case ChannelChoice::G:
        need(1, "g");
        break;
    case ChannelChoice::B:
        need(2, "b");
        break;
    case ChannelChoice::A:
        if (spec.alpha_channel >= 0)
            mImpl->channel = spec.alpha_channel;
        else if (n == 2 || n == 4)
            mImpl->channel = n - 1;
        else
            throw Error(path, "has no alpha channel");
        break;
    case ChannelChoice::Luma:
        if (n < 3)
            throw Error(path,
                        "luma needs an RGB image; it has " + std::to_string(n) + " channel(s)");
        mImpl->luma = true;
        break;
    case ChannelChoice::Rgb:
        if (n < 3)
            throw Error(path, "holds no colour: it has " + std::to_string(n) +
                                  " channel(s), R, G and B need 3");
        mImpl->count = 3;
        break;
    }
}

ImageFile::~ImageFile() = default;
ImageFile::ImageFile(ImageFile&&) noexcept = default;
ImageFile& ImageFile::operator=(ImageFile&&) noexcept = default;

const unsigned char* ImageFile::decodeRows(int y0, int rows) {
    const OIIO::TypeDesc format = readFormatOf(mType);
    const int chBegin = mImpl->luma ? 0 : mImpl->channel;
    const int chCount = mImpl->luma ? 3 : mImpl->count;
    const std::size_t pixels = std::size_t(rows) * std::size_t(mWidth);
    std::vector<unsigned char>& scratch = mImpl->scratch;
    scratch.resize(pixels * chCount * format.size());
    const OIIO::ImageSpec& spec = mImpl->input->spec();
    core::StderrCapture capture;
    const bool ok = mImpl->input->read_scanlines(0, 0, spec.y + y0, spec.y + y0 + rows, 0, chBegin,
                                                 chBegin + chCount, format, scratch.data());
    // A truncated TIFF or JPEG decodes "successfully" with the missing rows zero: OIIO says
    // so only through its error state, so a read that left an error pending failed too.
    if (!ok || mImpl->input->has_error()) {
        capture.failed();
        const std::string why = core::firstLine(mImpl->input->geterror());
        // Close now and drop what closing a broken file reports: an ImageInput destroyed
        // with errors pending prints them to stderr, and one line is all the user gets.
        mImpl->input->close();
        mImpl->input->geterror();
        mImpl->input.reset();
        throw Error(mPath, "cannot read rows " + std::to_string(y0) + "-" +
                               std::to_string(y0 + rows - 1) +
                               " (truncated or corrupt image?): " + why);
    }
    return scratch.data();
}

void ImageFile::readRows(int y0, int rows, float* out) {
    const unsigned char* raw = decodeRows(y0, rows);
    const std::size_t pixels = std::size_t(rows) * std::size_t(mWidth);
    const int chCount = mImpl->luma ? 3 : mImpl->count;
    const bool luma = mImpl->luma;
    switch (mType) {
    case SampleType::UInt8:
        convertRows<uint8_t>(raw, pixels, chCount, luma, out);
        break;
    case SampleType::UInt16:
        convertRows<uint16_t>(raw, pixels, chCount, luma, out);
        break;
    case SampleType::Int16:
        convertRows<int16_t>(raw, pixels, chCount, luma, out);
        break;
    case SampleType::UInt32:
        convertRows<uint32_t>(raw, pixels, chCount, luma, out);
        break;
    default:
        convertRows<float>(raw, pixels, chCount, luma, out);
        break;
    }
}

void ImageFile::readRows(int y0, int rows, std::uint8_t* out) {
    if (mType != SampleType::UInt8 || mImpl->luma)
        throw std::logic_error("ImageFile::readRows() as bytes of an image that is not 8-bit or "
                               "is read as luma");
    const unsigned char* raw = decodeRows(y0, rows);
    convertRows<uint8_t>(raw, std::size_t(rows) * std::size_t(mWidth), mImpl->count, false, out);
}

} // namespace scanvdb::io
