#include <scanvdb/core/FileName.h>
#include <scanvdb/output/ImageWriter.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/output/ImageProxy.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace fs = std::filesystem;

namespace scanvdb::output {

namespace {

enum class Encoding { Float, Byte };

struct FormatInfo {
    Encoding encoding;
    int channels;  ///< 4 (RGBA) or 3 (RGB, alpha dropped)
    bool matrices; ///< the format stores camera matrices
};

FormatInfo formatFor(const fs::path& path) {
    const std::string ext = core::lowerExtension(path);
    if (ext == ".exr")
        return {Encoding::Float, 4, true};
    if (ext == ".tif" || ext == ".tiff")
        return {Encoding::Float, 4, true};
    if (ext == ".png")
        return {Encoding::Byte, 4, false};
    if (ext == ".jpg" || ext == ".jpeg")
        return {Encoding::Byte, 3, false};
    if (ext == ".gif")
        return {Encoding::Byte, 3, false};
    throw Error(path.string(),
                "unsupported image format '" + ext + "' (use .png, .exr, .tif, .jpg or .gif)");
}

std::uint8_t toByte(float v) {
    if (!(v > 0.f))
        return 0; // also NaN
    if (v >= 1.f)
        return 255;
    return std::uint8_t(std::lround(v * 255.f));
}

/// The film's colour in @a channels channels, display encoded for 8-bit formats. In parallel
/// over pixel ranges (each byte depends on its own pixel only): on one thread the transfer
/// curve's power was a large part of writing a PNG.
std::vector<std::uint8_t> encodeBytes(const render::Film& film, int channels) {
    std::vector<std::uint8_t> out(film.pixelCount() * std::size_t(channels));
    const float* src = film.rgba();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, film.pixelCount(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              for (int c = 0; c < 3; ++c)
                                  out[i * channels + c] =
                                      toByte(render::linearToSrgb(src[4 * i + c]));
                              if (channels == 4)
                                  out[i * channels + 3] = toByte(src[4 * i + 3]);
                          }
                      });
    return out;
}

/// The film's RGBA with colour associated with alpha, as EXR and TIFF mean it: the film holds
/// colour and alpha apart (a miss has the background's colour and alpha as given), so a miss
/// under a background of alpha A holds its colour times A. Empty when every alpha is 1 (hits
/// always are), where the film's own RGBA is that already.
std::vector<float> associatedRgba(const render::Film& film) {
    const float* src = film.rgba();
    const std::size_t n = film.pixelCount();
    std::size_t i = 0;
    while (i < n && src[4 * i + 3] == 1.f)
        ++i;
    if (i == n)
        return {};
    std::vector<float> out(src, src + 4 * n);
    for (; i < n; ++i) {
        float* px = &out[4 * i];
        for (int c = 0; c < 3; ++c)
            px[c] *= px[3];
    }
    return out;
}

/// An 8-bit picture of encodeBytes(): sRGB, and colour not associated with alpha, as PNG
/// stores it. Without the second, OpenImageIO takes the colour as associated and divides it by
/// alpha: a background of alpha 0.5 came out twice as bright (alpha 0 and 1 it leaves alone).
void setDisplayBytes(OIIO::ImageSpec& spec) {
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("oiio:UnassociatedAlpha", 1);
}

void setPngEncoding(OIIO::ImageSpec& spec, PngEncoding e) {
    spec.attribute("png:compressionLevel", e.zlibLevel);
    spec.attribute("png:filter", e.rowFilter);
}

void setMatrix(OIIO::ImageSpec& spec, const char* name, const Matrix44& m) {
    float f[16];
    for (int i = 0; i < 16; ++i)
        f[i] = float(m[i]);
    spec.attribute(name, OIIO::TypeMatrix44, f);
}

void setMatrices(OIIO::ImageSpec& spec, const CameraMatrices& m) {
    setMatrix(spec, "worldtocamera", m.worldToCamera);
    setMatrix(spec, "worldtoscreen", m.worldToScreen);
    setMatrix(spec, "worldtoNDC", m.worldToNDC);
}

/// An OIIO writer for @a target's format that writes through @a proxy.
std::unique_ptr<OIIO::ImageOutput> createOutput(const fs::path& target, CheckedProxy& proxy) {
    auto out = OIIO::ImageOutput::create(target.string());
    if (!out)
        throw Error(target.string(), "cannot create an image writer: " + OIIO::geterror());
    if (!out->set_ioproxy(&proxy))
        throw Error(target.string(), "this image format cannot be written safely here");
    return out;
}

/// Throws the failure of the write that made @a out fail: the checked file's own error (the
/// system's words: "File too large") when there is one, else OIIO's message.
[[noreturn]] void fail(const fs::path& target, OIIO::ImageOutput& out, const std::string& what,
                       core::CheckedFile* file = nullptr) {
    if (file && file->failed())
        throw Error(target.string(), file->error());
    std::string msg = out.geterror();
    if (msg.empty())
        msg = OIIO::geterror();
    throw Error(target.string(), what + (msg.empty() ? "" : ": " + msg));
}

/// One picture to @a out.
void writeOne(core::PendingOutput& pending, const render::Film& film,
              const CameraMatrices* matrices) {
    const fs::path& target = pending.target();
    if (film.width() < 1 || film.height() < 1)
        throw Error(target.string(), "empty image");
    const FormatInfo fmt = formatFor(target);
    requireImageSize(target, film.width(), film.height());
    // The pixels in the file's form first: an allocation that fails then fails before the
    // image library has an open file, which it would complain about on stderr when dropped.
    std::vector<float> associated;
    std::vector<std::uint8_t> bytes;
    if (fmt.encoding == Encoding::Float)
        associated = associatedRgba(film);
    else
        bytes = encodeBytes(film, fmt.channels);
    core::CheckedFile& file = pending.open();
    CheckedProxy proxy(file, target.string());
    auto out = createOutput(target, proxy);
    const OIIO::TypeDesc type =
        fmt.encoding == Encoding::Float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(film.width(), film.height(), fmt.channels, type);
    if (fmt.channels == 4)
        spec.alpha_channel = 3;
    if (film.pixelAspect() != 1.0)
        spec.attribute("PixelAspectRatio", float(film.pixelAspect()));
    if (fmt.encoding == Encoding::Byte)
        setDisplayBytes(spec);
    if (matrices && fmt.matrices)
        setMatrices(spec, *matrices);
    const std::string ext = core::lowerExtension(target);
    if (ext == ".exr")
        spec.attribute("compression", "zip");
    if (ext == ".png")
        setPngEncoding(spec, kPngFileEncoding);
    if (!out->open(target.string(), spec))
        fail(target, *out, "cannot open for writing", &file);
    const bool ok = fmt.encoding == Encoding::Float
                        ? out->write_image(OIIO::TypeDesc::FLOAT,
                                           associated.empty() ? film.rgba() : associated.data())
                        : out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    if (!ok)
        fail(target, *out, "cannot write image", &file);
    if (!out->close())
        fail(target, *out, "cannot finish writing", &file);
    out.reset();
    pending.finish(); // throws the first failed write, which some image libraries ignore
}

} // namespace

std::uint8_t displayByte(float linear) {
    return toByte(render::linearToSrgb(linear));
}

void requireImageFormat(const fs::path& path) {
    formatFor(path);
}

void requireImageSize(const fs::path& path, int width, int height) {
    const fs::path named =
        isFramePattern(path.string()) ? fs::path(frameFileName(path.string(), 0)) : path;
    const std::string ext = core::lowerExtension(named);
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    constexpr long long kMaxGifPixels = 4096LL * 4096LL;
    if (ext == ".gif" && (long long)width * height > kMaxGifPixels)
        throw Error(path.string(), "a GIF frame holds at most 4096x4096 pixels (16777216), not " +
                                       size + " (use .png)");
    constexpr int kMaxJpegSide = 65500;
    if ((ext == ".jpg" || ext == ".jpeg") && (width > kMaxJpegSide || height > kMaxJpegSide))
        throw Error(path.string(), "a JPEG side is at most 65500 pixels, not " + size);
}

void requireAovFormat(const fs::path& path) {
    if (core::lowerExtension(path) != ".exr")
        throw Error(path.string(), "an AOV file must be an OpenEXR file (.exr)");
}

void writeImage(core::PendingOutput& out, const render::Film& film,
                const CameraMatrices* matrices) {
    writeOne(out, film, matrices);
}

void writeImage(const fs::path& path, const render::Film& film, bool overwrite,
                const CameraMatrices* matrices) {
    formatFor(path); // reject unknown extensions before touching the file system
    core::OutputSet outputs(overwrite);
    writeOne(outputs.add(path), film, matrices);
    outputs.commit();
}

void writeAovExr(core::PendingOutput& pending, const render::Film& film,
                 const CameraMatrices& matrices) {
    const fs::path& path = pending.target();
    requireAovFormat(path);
    if (film.width() < 1 || film.height() < 1)
        throw Error(path.string(), "empty image");
    if (!film.hasAovs())
        throw std::invalid_argument("writeAovExr: the film was rendered without AOV planes");
    core::CheckedFile& file = pending.open();
    CheckedProxy proxy(file, path.string());
    auto out = createOutput(path, proxy);
    constexpr int kChannels = 11;
    OIIO::ImageSpec spec(film.width(), film.height(), kChannels, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "Z", "P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("compression", "zip");
    if (film.pixelAspect() != 1.0)
        spec.attribute("PixelAspectRatio", float(film.pixelAspect()));
    setMatrices(spec, matrices);

    const std::size_t n = film.pixelCount();
    std::vector<float> data(n * kChannels);
    for (std::size_t i = 0; i < n; ++i) {
        float* d = &data[i * kChannels];
        // Coverage alpha over the surface alone (associated, as EXR expects): the pixel's
        // colour and A = 1 where the ray hit, 0 (and no background) where it missed.
        if (film.hit(int(i % std::size_t(film.width())), int(i / std::size_t(film.width())))) {
            std::copy_n(film.rgba() + 4 * i, 3, d);
            d[3] = 1.f;
        } else {
            std::fill_n(d, 4, 0.f);
        }
        d[4] = film.z()[i];
        std::copy_n(film.p() + 3 * i, 3, d + 5);
        std::copy_n(film.n() + 3 * i, 3, d + 8);
    }
    if (!out->open(path.string(), spec))
        fail(path, *out, "cannot open for writing", &file);
    if (!out->write_image(OIIO::TypeDesc::FLOAT, data.data()))
        fail(path, *out, "cannot write image", &file);
    if (!out->close())
        fail(path, *out, "cannot finish writing", &file);
    out.reset();
    pending.finish();
}

void writeAovExr(const fs::path& path, const render::Film& film, const CameraMatrices& matrices,
                 bool overwrite) {
    requireAovFormat(path);
    core::OutputSet outputs(overwrite);
    writeAovExr(outputs.add(path), film, matrices);
    outputs.commit();
}

bool isFramePattern(const std::string& pattern) {
    return fs::path(pattern).filename().string().find('#') != std::string::npos;
}

std::string frameFileName(const std::string& pattern, int frame) {
    const std::size_t begin = pattern.find('#');
    if (begin == std::string::npos)
        throw Error(pattern, "has no '#' for the frame number");
    std::size_t end = begin;
    while (end < pattern.size() && pattern[end] == '#')
        ++end;
    std::string number = std::to_string(frame);
    if (number.size() < end - begin)
        number.insert(0, end - begin - number.size(), '0');
    return pattern.substr(0, begin) + number + pattern.substr(end);
}

/// The open GIF of an AnimationWriter: OIIO's writer and the proxy it writes through.
struct AnimationWriter::Gif {
    core::PendingOutput* pending = nullptr;
    core::CheckedFile* file = nullptr;
    std::unique_ptr<CheckedProxy> proxy;
    std::unique_ptr<OIIO::ImageOutput> out;
};

AnimationWriter::AnimationWriter(core::OutputSet& outputs, const std::string& path, int frames,
                                 int fps, int firstFrame)
    : mPath(path), mFrames(frames), mFps(fps) {
    if (frames < 1)
        throw Error(path, "no frames to write");
    if (firstFrame < 0)
        throw Error(path, "frame numbers start at 0");
    if (isFramePattern(path)) {
        // Claim every target first: a refused name must not leave a partial sequence.
        for (int i = firstFrame; i < firstFrame + frames; ++i) {
            const fs::path name = frameFileName(path, i);
            formatFor(name);
            mSequence.push_back(&outputs.add(name));
        }
        return;
    }
    if (core::lowerExtension(path) != ".gif")
        throw Error(path, "an animation needs a .gif file or a name with '#' for the frame "
                          "number (e.g. frame_###.png)");
    if (firstFrame != 0)
        throw Error(path, "a part of an animation is written as numbered frames (a name with "
                          "'#'); assemble the GIF from all of them");
    if (fps < 1 || fps > 100)
        throw Error(path, "frames per second must lie in 1..100");
    mGif = std::make_unique<Gif>();
    mGif->pending = &outputs.add(path);
}

AnimationWriter::~AnimationWriter() = default;

void AnimationWriter::add(const render::Film& film) {
    if (!mGif) {
        if (mWritten >= mFrames)
            throw Error(mPath, "more frames than announced");
        if (mWritten > 0 && (film.width() != mWidth || film.height() != mHeight))
            throw Error(mPath, "animation frames differ in size");
        mWidth = film.width();
        mHeight = film.height();
        writeOne(*mSequence[std::size_t(mWritten++)], film, nullptr);
        return;
    }
    const std::vector<std::uint8_t> bytes = encodeBytes(film, 3);
    addRgb(bytes.data(), film.width(), film.height());
}

void AnimationWriter::addRgb(const std::uint8_t* rgb, int width, int height) {
    if (!mGif)
        throw Error(mPath, "8-bit frames are added to GIFs only");
    if (mWritten >= mFrames)
        throw Error(mPath, "more frames than announced");
    if (width < 1 || height < 1)
        throw Error(mPath, "empty frame");
    requireImageSize(mPath, width, height);
    if (mWritten > 0 && (width != mWidth || height != mHeight))
        throw Error(mPath, "animation frames differ in size");
    mWidth = width;
    mHeight = height;
    const int i = mWritten++;
    const fs::path& target = mGif->pending->target();
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    const int rate[2] = {mFps, 1};
    spec.attribute("FramesPerSecond", OIIO::TypeRational, rate);
    spec.attribute("oiio:Movie", 1);
    spec.attribute("oiio:LoopCount", 0);
    if (i == 0) {
        mGif->file = &mGif->pending->open();
        mGif->proxy = std::make_unique<CheckedProxy>(*mGif->file, target.string());
        mGif->out = createOutput(target, *mGif->proxy);
        if (mFrames > 1 && !mGif->out->supports("multiimage"))
            throw Error(mPath, "this OpenImageIO cannot write animated GIFs");
        // GIF frames are all the same size: announce them all, then append one at a time.
        const std::vector<OIIO::ImageSpec> specs(std::size_t(mFrames), spec);
        if (!mGif->out->open(target.string(), mFrames, specs.data()))
            fail(target, *mGif->out, "cannot open for writing", mGif->file);
    } else if (!mGif->out->open(target.string(), spec, OIIO::ImageOutput::AppendSubimage)) {
        fail(target, *mGif->out, "cannot append frame " + std::to_string(i), mGif->file);
    }
    if (!mGif->out->write_image(OIIO::TypeDesc::UINT8, rgb))
        fail(target, *mGif->out, "cannot write frame " + std::to_string(i), mGif->file);
}

void AnimationWriter::finish() {
    if (mWritten != mFrames)
        throw Error(mPath, std::to_string(mWritten) + " of " + std::to_string(mFrames) +
                               " frames were written");
    if (!mGif)
        return;
    if (!mGif->out->close())
        fail(mGif->pending->target(), *mGif->out, "cannot finish writing", mGif->file);
    mGif->out.reset();
    mGif->pending->finish();
}

void writeAnimation(const std::string& path, const std::vector<render::Film>& frames, int fps,
                    bool overwrite) {
    if (frames.empty())
        throw Error(path, "no frames to write");
    core::OutputSet outputs(overwrite);
    AnimationWriter writer(outputs, path, int(frames.size()), fps);
    for (const auto& f : frames)
        writer.add(f);
    writer.finish();
    outputs.commit();
}

std::vector<unsigned char> encodeImage(const render::Film& film, MemoryFormat format,
                                       int jpegQuality) {
    const bool png = format == MemoryFormat::Png;
    const char* name = png ? "frame.png" : "frame.jpg";
    if (film.width() < 1 || film.height() < 1)
        throw Error(name, "empty image");
    auto out = OIIO::ImageOutput::create(name);
    if (!out)
        throw Error(name, "cannot create an image writer: " + OIIO::geterror());
    if (!out->supports("ioproxy"))
        throw Error(name, "this OpenImageIO cannot encode to memory");
    const int channels = png ? 4 : 3;
    OIIO::ImageSpec spec(film.width(), film.height(), channels, OIIO::TypeDesc::UINT8);
    if (png)
        spec.alpha_channel = 3;
    if (png)
        setPngEncoding(spec, kPngFrameEncoding);
    setDisplayBytes(spec);
    if (!png)
        spec.attribute("Compression", "jpeg:" + std::to_string(std::clamp(jpegQuality, 1, 100)));
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->set_ioproxy(&proxy) || !out->open(name, spec))
        fail(name, *out, "cannot encode");
    const std::vector<std::uint8_t> pixels = encodeBytes(film, channels);
    if (!out->write_image(OIIO::TypeDesc::UINT8, pixels.data()))
        fail(name, *out, "cannot encode");
    if (!out->close())
        fail(name, *out, "cannot finish encoding");
    return bytes;
}

} // namespace scanvdb::output
