#include <scanvdb/output/GifAssembly.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/FileName.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/core/StderrCapture.h>
#include <scanvdb/output/ImageWriter.h>

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <memory>

namespace scanvdb::output {

namespace {

/// One frame file as display-encoded 8-bit RGB.
struct Frame {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
};

[[noreturn]] void readFailure(const std::string& path, OIIO::ImageInput* in,
                              core::StderrCapture& capture, const std::string& what) {
    capture.failed();
    std::string why = in ? in->geterror() : OIIO::geterror();
    if (in) {
        // An ImageInput destroyed with errors pending prints them: drop them first.
        in->close();
        in->geterror();
    }
    throw Error(path, what + ": " + core::firstLine(why));
}

/// @a path's frame for @a gif; when @a first is given, @a path must have its size. Both are
/// checked from the header, before any pixel is decoded.
Frame readFrame(const std::string& path, const std::string& gif, const Frame* first,
                const std::string& firstPath) {
    core::requireReadable(path);
    core::StderrCapture capture;
    // PNG keeps colour apart from alpha, and so does the GIF (which drops alpha): read it so,
    // where OpenImageIO would multiply the colour by alpha (a transparent background's colour
    // would turn black).
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in)
        readFailure(path, nullptr, capture, "cannot read as an image");
    const OIIO::ImageSpec& spec = in->spec();
    Frame f;
    f.width = spec.width;
    f.height = spec.height;
    const int n = spec.nchannels;
    if (f.width < 1 || f.height < 1 || spec.depth > 1 || n < 1)
        throw Error(path, "is not a 2D image");
    if (first && (f.width != first->width || f.height != first->height))
        throw Error(path, "is " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                              ", but the first frame (" + firstPath + ") is " +
                              std::to_string(first->width) + "x" + std::to_string(first->height));
    if (!first)
        requireImageSize(gif, f.width, f.height);
    const std::size_t pixels = std::size_t(f.width) * std::size_t(f.height);
    const bool floats = spec.format.is_floating_point();
    // Grey frames repeat their one channel; colour frames give R, G, B (alpha is dropped).
    const int channels = n >= 3 ? 3 : 1;
    std::vector<float> linear;
    std::vector<std::uint8_t> bytes;
    bool ok;
    if (floats) {
        // EXR and TIFF hold colour associated with alpha (writeImage() multiplies): divide it
        // out where alpha is above 0; where it is 0 the colour is gone, and stays black.
        const bool alpha = channels == 3 && spec.alpha_channel == 3;
        const int read = alpha ? 4 : channels;
        std::vector<float> all(pixels * read);
        ok = in->read_image(0, 0, 0, read, OIIO::TypeDesc::FLOAT, all.data());
        linear.resize(pixels * channels);
        for (std::size_t p = 0; p < pixels; ++p) {
            const float a = alpha ? all[p * 4 + 3] : 1.f;
            for (int c = 0; c < channels; ++c)
                linear[p * channels + c] =
                    a > 0.f && a != 1.f ? all[p * read + c] / a : all[p * read + c];
        }
    } else {
        bytes.resize(pixels * channels);
        ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, bytes.data());
    }
    if (!ok || in->has_error())
        readFailure(path, in.get(), capture, "cannot read (truncated or corrupt image?)");
    f.rgb.resize(pixels * 3);
    for (std::size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 3; ++c) {
            const std::size_t src = p * channels + (channels == 3 ? c : 0);
            f.rgb[p * 3 + c] = floats ? displayByte(linear[src]) : bytes[src];
        }
    return f;
}

} // namespace

void assembleGif(core::OutputSet& outputs, const std::string& path,
                 const std::vector<std::string>& frames, int fps) {
    if (frames.empty())
        throw Error(path, "no frames to assemble");
    if (isFramePattern(path) || core::lowerExtension(path) != ".gif")
        throw Error(path, "the assembled animation must be a .gif file");
    AnimationWriter writer(outputs, path, int(frames.size()), fps);
    Frame first;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        Frame f = readFrame(frames[i], path, i > 0 ? &first : nullptr, frames[0]);
        writer.addRgb(f.rgb.data(), f.width, f.height);
        if (i == 0) {
            first.width = f.width;
            first.height = f.height;
        }
    }
    writer.finish();
}

} // namespace scanvdb::output
