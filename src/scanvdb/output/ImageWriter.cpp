#include <scanvdb/output/ImageWriter.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/AtomicOutput.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <memory>

namespace fs = std::filesystem;

namespace scanvdb::output {

namespace {

enum class Encoding { Float, Byte };

std::string lowerExtension(const fs::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

struct FormatInfo {
    Encoding encoding;
    int channels; ///< 4 (RGBA) or 3 (RGB, alpha dropped)
    bool matrices; ///< the format stores camera matrices
};

FormatInfo formatFor(const fs::path& path)
{
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") return {Encoding::Float, 4, true};
    if (ext == ".tif" || ext == ".tiff") return {Encoding::Float, 4, true};
    if (ext == ".png") return {Encoding::Byte, 4, false};
    if (ext == ".jpg" || ext == ".jpeg") return {Encoding::Byte, 3, false};
    if (ext == ".gif") return {Encoding::Byte, 3, false};
    throw Error(path.string(), "unsupported image format '" + ext +
                                   "' (use .png, .exr, .tif, .jpg or .gif)");
}

std::uint8_t toByte(float v)
{
    if (!(v > 0.f)) return 0; // also NaN
    if (v >= 1.f) return 255;
    return std::uint8_t(std::lround(v * 255.f));
}

/// The film's colour in @a channels channels, display encoded for 8-bit formats.
std::vector<std::uint8_t> encodeBytes(const render::Film& film, int channels)
{
    std::vector<std::uint8_t> out(film.pixelCount() * std::size_t(channels));
    const float* src = film.rgba();
    for (std::size_t i = 0; i < film.pixelCount(); ++i) {
        for (int c = 0; c < 3; ++c) out[i * channels + c] = toByte(render::linearToSrgb(src[4 * i + c]));
        if (channels == 4) out[i * channels + 3] = toByte(src[4 * i + 3]);
    }
    return out;
}

void setMatrix(OIIO::ImageSpec& spec, const char* name, const Matrix44& m)
{
    float f[16];
    for (int i = 0; i < 16; ++i) f[i] = float(m[i]);
    spec.attribute(name, OIIO::TypeMatrix44, f);
}

void setMatrices(OIIO::ImageSpec& spec, const CameraMatrices& m)
{
    setMatrix(spec, "worldtocamera", m.worldToCamera);
    setMatrix(spec, "worldtoscreen", m.worldToScreen);
    setMatrix(spec, "worldtoNDC", m.worldToNDC);
}

std::unique_ptr<OIIO::ImageOutput> createOutput(const fs::path& temp, const fs::path& target)
{
    auto out = OIIO::ImageOutput::create(temp.string());
    if (!out)
        throw Error(target.string(), "cannot create an image writer: " + OIIO::geterror());
    return out;
}

[[noreturn]] void fail(const fs::path& target, OIIO::ImageOutput& out, const std::string& what)
{
    std::string msg = out.geterror();
    if (msg.empty()) msg = OIIO::geterror();
    throw Error(target.string(), what + (msg.empty() ? "" : ": " + msg));
}

/// One picture to @a temp, named @a target in errors.
void writeOne(const fs::path& temp, const fs::path& target, const render::Film& film,
              const CameraMatrices* matrices)
{
    if (film.width() < 1 || film.height() < 1) throw Error(target.string(), "empty image");
    const FormatInfo fmt = formatFor(target);
    auto out = createOutput(temp, target);
    const OIIO::TypeDesc type =
        fmt.encoding == Encoding::Float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(film.width(), film.height(), fmt.channels, type);
    if (fmt.channels == 4) spec.alpha_channel = 3;
    if (film.pixelAspect() != 1.0) spec.attribute("PixelAspectRatio", float(film.pixelAspect()));
    if (fmt.encoding == Encoding::Byte) spec.attribute("oiio:ColorSpace", "sRGB");
    if (matrices && fmt.matrices) setMatrices(spec, *matrices);
    if (lowerExtension(target) == ".exr") spec.attribute("compression", "zip");
    if (!out->open(temp.string(), spec)) fail(target, *out, "cannot open for writing");
    bool ok;
    if (fmt.encoding == Encoding::Float) {
        ok = out->write_image(OIIO::TypeDesc::FLOAT, film.rgba());
    } else {
        const std::vector<std::uint8_t> bytes = encodeBytes(film, fmt.channels);
        ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok) fail(target, *out, "cannot write image");
    if (!out->close()) fail(target, *out, "cannot finish writing");
}

} // namespace

void writeImage(const fs::path& path, const render::Film& film, bool overwrite,
                const CameraMatrices* matrices)
{
    formatFor(path); // reject unknown extensions before touching the file system
    core::AtomicOutput target(path, overwrite);
    writeOne(target.tempPath(), path, film, matrices);
    target.commit();
}

void writeAovExr(const fs::path& path, const render::Film& film, const CameraMatrices& matrices,
                 bool overwrite)
{
    if (lowerExtension(path) != ".exr")
        throw Error(path.string(), "an AOV file must be an OpenEXR file (.exr)");
    if (film.width() < 1 || film.height() < 1) throw Error(path.string(), "empty image");
    core::AtomicOutput target(path, overwrite);
    auto out = createOutput(target.tempPath(), path);
    constexpr int kChannels = 11;
    OIIO::ImageSpec spec(film.width(), film.height(), kChannels, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A", "Z", "P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z"};
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("compression", "zip");
    if (film.pixelAspect() != 1.0) spec.attribute("PixelAspectRatio", float(film.pixelAspect()));
    setMatrices(spec, matrices);

    const std::size_t n = film.pixelCount();
    std::vector<float> data(n * kChannels);
    for (std::size_t i = 0; i < n; ++i) {
        float* d = &data[i * kChannels];
        std::copy_n(film.rgba() + 4 * i, 4, d);
        d[4] = film.z()[i];
        std::copy_n(film.p() + 3 * i, 3, d + 5);
        std::copy_n(film.n() + 3 * i, 3, d + 8);
    }
    if (!out->open(target.tempPath().string(), spec)) fail(path, *out, "cannot open for writing");
    if (!out->write_image(OIIO::TypeDesc::FLOAT, data.data()))
        fail(path, *out, "cannot write image");
    if (!out->close()) fail(path, *out, "cannot finish writing");
    target.commit();
}

bool isFramePattern(const std::string& pattern)
{
    return fs::path(pattern).filename().string().find('#') != std::string::npos;
}

std::string frameFileName(const std::string& pattern, int frame)
{
    const std::size_t begin = pattern.find('#');
    if (begin == std::string::npos) throw Error(pattern, "has no '#' for the frame number");
    std::size_t end = begin;
    while (end < pattern.size() && pattern[end] == '#') ++end;
    std::string number = std::to_string(frame);
    if (number.size() < end - begin) number.insert(0, end - begin - number.size(), '0');
    return pattern.substr(0, begin) + number + pattern.substr(end);
}

void writeAnimation(const std::string& path, const std::vector<render::Film>& frames, int fps,
                    bool overwrite)
{
    if (frames.empty()) throw Error(path, "no frames to write");
    for (const auto& f : frames) {
        if (f.width() != frames[0].width() || f.height() != frames[0].height())
            throw Error(path, "animation frames differ in size");
    }
    if (isFramePattern(path)) {
        // Claim every target first: a refused overwrite must not leave a partial sequence.
        std::vector<std::unique_ptr<core::AtomicOutput>> targets;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const fs::path name = frameFileName(path, int(i));
            formatFor(name);
            targets.push_back(std::make_unique<core::AtomicOutput>(name, overwrite));
        }
        for (std::size_t i = 0; i < frames.size(); ++i)
            writeOne(targets[i]->tempPath(), targets[i]->target(), frames[i], nullptr);
        for (auto& t : targets) t->commit();
        return;
    }
    if (lowerExtension(path) != ".gif")
        throw Error(path, "an animation needs a .gif file or a name with '#' for the frame "
                          "number (e.g. frame_###.png)");
    if (fps < 1 || fps > 100) throw Error(path, "frames per second must lie in 1..100");

    core::AtomicOutput target(path, overwrite);
    auto out = createOutput(target.tempPath(), path);
    if (frames.size() > 1 && !out->supports("multiimage"))
        throw Error(path, "this OpenImageIO cannot write animated GIFs");
    OIIO::ImageSpec spec(frames[0].width(), frames[0].height(), 3, OIIO::TypeDesc::UINT8);
    const int rate[2] = {fps, 1};
    spec.attribute("FramesPerSecond", OIIO::TypeRational, rate);
    spec.attribute("oiio:Movie", 1);
    spec.attribute("oiio:LoopCount", 0);
    const std::vector<OIIO::ImageSpec> specs(frames.size(), spec);
    const std::string temp = target.tempPath().string();
    if (!out->open(temp, int(specs.size()), specs.data()))
        fail(path, *out, "cannot open for writing");
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (i > 0 && !out->open(temp, specs[i], OIIO::ImageOutput::AppendSubimage))
            fail(path, *out, "cannot append frame " + std::to_string(i));
        const std::vector<std::uint8_t> bytes = encodeBytes(frames[i], 3);
        if (!out->write_image(OIIO::TypeDesc::UINT8, bytes.data()))
            fail(path, *out, "cannot write frame " + std::to_string(i));
    }
    if (!out->close()) fail(path, *out, "cannot finish writing");
    target.commit();
}

std::vector<unsigned char> encodeImage(const render::Film& film, MemoryFormat format,
                                       int jpegQuality)
{
    const bool png = format == MemoryFormat::Png;
    const char* name = png ? "frame.png" : "frame.jpg";
    if (film.width() < 1 || film.height() < 1) throw Error(name, "empty image");
    auto out = OIIO::ImageOutput::create(name);
    if (!out) throw Error(name, "cannot create an image writer: " + OIIO::geterror());
    if (!out->supports("ioproxy")) throw Error(name, "this OpenImageIO cannot encode to memory");
    const int channels = png ? 4 : 3;
    OIIO::ImageSpec spec(film.width(), film.height(), channels, OIIO::TypeDesc::UINT8);
    if (png) spec.alpha_channel = 3;
    // Frames are encoded per request: the fastest zlib level, for a bigger but quicker PNG.
    if (png) spec.attribute("png:compressionLevel", 1);
    if (png) spec.attribute("png:filter", 0x08); // PNG_FILTER_NONE: no per-row filter search
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!png) spec.attribute("Compression", "jpeg:" + std::to_string(std::clamp(jpegQuality, 1, 100)));
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    if (!out->set_ioproxy(&proxy) || !out->open(name, spec)) fail(name, *out, "cannot encode");
    const std::vector<std::uint8_t> pixels = encodeBytes(film, channels);
    if (!out->write_image(OIIO::TypeDesc::UINT8, pixels.data())) fail(name, *out, "cannot encode");
    if (!out->close()) fail(name, *out, "cannot finish encoding");
    return bytes;
}

} // namespace scanvdb::output
