#pragma once

/// @file ImageWriter.h
/// @brief Writing rendered films: pictures, multi-channel AOV EXRs, animated GIFs and numbered
/// frame sequences, all through OpenImageIO and AtomicOutput.
///
/// The format follows the file extension (OIIO's choice):
/// - .exr: float RGBA, linear, as rendered.
/// - .tif / .tiff: float RGBA, linear.
/// - .png: 8-bit RGBA; .jpg / .jpeg: 8-bit RGB; .gif: 8-bit RGB. 8-bit files are display
///   encoded: each linear value is clamped to [0, 1], passed through the sRGB transfer curve
///   and rounded to the nearest of 256 levels (alpha is only clamped and rounded). Formats
///   without alpha get the colour as rendered (the renderer already filled misses with the
///   background colour).
/// Every file is written through a core::PendingOutput (a checked temporary beside the target,
/// moved into place when its core::OutputSet commits): callers with several outputs claim them
/// all in one set before any work; the path overloads are that with a set of one. Errors throw
/// scanvdb::Error naming the file.

#include <scanvdb/render/Film.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace scanvdb::core {
class OutputSet;
class PendingOutput;
} // namespace scanvdb::core

namespace scanvdb::output {

/// A 4x4 matrix in Imath M44f order: row-major, row vectors (p' = p * M), translation in the
/// last row. OpenVDB's Mat4d has the same layout.
using Matrix44 = std::array<double, 16>;

/// Camera matrices stored as the standard attributes `worldtocamera`, `worldtoscreen` (and
/// `worldtoNDC`), which OIIO maps to OpenEXR's worldToCamera/worldToScreen/worldToNDC.
struct CameraMatrices {
    Matrix44 worldToCamera{};
    Matrix44 worldToScreen{};
    Matrix44 worldToNDC{};
};

/// A linear value as an 8-bit file stores it: clamped to [0, 1], sRGB encoded, rounded.
std::uint8_t displayByte(float linear);

/// Throws scanvdb::Error naming @a path unless its extension is a picture format written here.
void requireImageFormat(const std::filesystem::path& path);
/// Throws scanvdb::Error naming @a path unless it names an OpenEXR file.
void requireAovFormat(const std::filesystem::path& path);
/// Throws scanvdb::Error naming @a path when a picture of @a width x @a height cannot be
/// written in its format (a name with '#' stands for its frames' format). A GIF frame holds at
/// most 4096x4096 pixels: OpenImageIO 2.4's GIF writer crashes on larger frames (4097x4097
/// wrote, 4096x4200 crashed in GifWriteFrame at a negative index, which an int product of
/// the pixel count and 127, overflowing above 16.9 million pixels, would explain). A JPEG side
/// is at most 65500 pixels (libjpeg's JPEG_MAX_DIMENSION).
void requireImageSize(const std::filesystem::path& path, int width, int height);

/// Writes the film's RGBA in the format of @a path's extension. @a matrices, when given, are
/// stored as metadata where the format can hold them (EXR, TIFF).
void writeImage(core::PendingOutput& out, const render::Film& film,
                const CameraMatrices* matrices = nullptr);
void writeImage(const std::filesystem::path& path, const render::Film& film, bool overwrite,
                const CameraMatrices* matrices = nullptr);

/// Writes an EXR with float channels R,G,B,A,Z,P.X,P.Y,P.Z,N.X,N.Y,N.Z: A is coverage (1 where
/// the ray hit, 0 where it missed) and R,G,B the hit's colour associated with it (0 on a miss,
/// whatever the background: the surface alone, to composite over anything), Z the ray depth
/// of the hit in world units (+inf where nothing was hit), P the world hit point, N the world
/// outward unit normal (0 where nothing was hit), plus the camera matrices. @a film must keep
/// its AOV planes (Film::hasAovs(), RenderSettings::aovs); std::invalid_argument otherwise.
void writeAovExr(core::PendingOutput& out, const render::Film& film,
                 const CameraMatrices& matrices);
void writeAovExr(const std::filesystem::path& path, const render::Film& film,
                 const CameraMatrices& matrices, bool overwrite);

/// True when @a pattern names a frame sequence: it contains a run of '#'.
bool isFramePattern(const std::string& pattern);

/// @a pattern with its first run of '#' replaced by @a frame, zero padded to the run's length
/// (frame_###.png, 7 -> frame_007.png). Throws scanvdb::Error when there is no '#'.
std::string frameFileName(const std::string& pattern, int frame);

/// An animation written frame by frame as it is rendered, so that memory holds one frame: a
/// .gif path gets one animated GIF (OIIO subimages appended one at a time, @a fps frames per
/// second, looping forever); a path with '#' gets one file per frame, numbered from
/// @a firstFrame (0 for a whole animation; a part of one, FrameRange.h, starts later, so that
/// parts written apart make one sequence). The constructor claims every target in @a outputs
/// (so a refused name stops the run before any rendering); the files appear when @a outputs
/// commits. All frames must have the same size.
class AnimationWriter {
public:
    AnimationWriter(core::OutputSet& outputs, const std::string& path, int frames, int fps,
                    int firstFrame = 0);
    ~AnimationWriter();
    AnimationWriter(const AnimationWriter&) = delete;
    AnimationWriter& operator=(const AnimationWriter&) = delete;

    /// Writes the next frame.
    void add(const render::Film& film);
    /// Writes the next frame of a GIF from 8-bit RGB already display encoded (what add()
    /// makes of a film, and what an 8-bit frame file holds): assembling a GIF from frame files
    /// this way gives the very bytes a GIF rendered at once has. GIFs only.
    void addRgb(const std::uint8_t* rgb, int width, int height);
    /// Completes the files; throws unless every announced frame was added.
    void finish();

private:
    struct Gif;
    std::string mPath;
    int mFrames, mFps;
    int mWritten = 0, mWidth = 0, mHeight = 0;
    std::vector<core::PendingOutput*> mSequence;
    std::unique_ptr<Gif> mGif;
};

/// Writes several films as one animation (AnimationWriter with a set of its own).
void writeAnimation(const std::string& path, const std::vector<render::Film>& frames, int fps,
                    bool overwrite);

/// How a PNG is compressed: a zlib level (0-9) and the libpng row filter used on every row (a
/// PNG_FILTER_* bit: 0x08 none, 0x10 sub, 0x20 up, 0x40 average, 0x80 Paeth). Both leave the
/// pixels as they are; they trade encoding time against file size.
struct PngEncoding {
    int zlibLevel;
    int rowFilter;
};

/// PNG files: level 3 with the Up filter on every row. OpenImageIO's default (level 6, and
/// libpng's search for the best of five filters on each row) makes renders a little smaller in
/// several times the time; docs/BENCHMARKS.md ("Before and after: first frames and files") has
/// the table of `scanvdb_bench png`, which measures it.
inline constexpr PngEncoding kPngFileEncoding{3, 0x20};
/// PNGs encoded per request (the viewer's frames): the fastest level, for the least time to the
/// first byte at the cost of size. The Up filter costs about what no filter does and keeps
/// smooth pictures (x-ray) much smaller.
inline constexpr PngEncoding kPngFrameEncoding{1, 0x20};

enum class MemoryFormat { Png, Jpeg };

/// The film encoded in memory (through an OIIO I/O proxy, no file), with the same 8-bit
/// display encoding as writeImage(): PNG as RGBA (kPngFrameEncoding: these are made per
/// request), JPEG as RGB at @a jpegQuality (1..100).
/// A PNG holds the same pixels as writeImage()'s .png of the same film.
std::vector<unsigned char> encodeImage(const render::Film& film, MemoryFormat format,
                                       int jpegQuality = 90);

} // namespace scanvdb::output
