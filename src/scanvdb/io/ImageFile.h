#pragma once

/// @file ImageFile.h
/// @brief One 2D image read through OpenImageIO, as stored numeric values of one channel.
///
/// Mosaic and stack readers share this: it opens any format OIIO reads, reports size and
/// sample type, and reads a band of rows of one channel (or Rec. 709 luma of RGB, or R, G and
/// B together) as floats holding the stored values (255 stays 255; mapping to [0,1] is the
/// converter's job).

#include <scanvdb/core/NameTable.h>
#include <scanvdb/io/VolumeSource.h>

#include <cstdint>
#include <memory>
#include <string>

namespace scanvdb::io {

/// Which samples of a pixel are read. Rgb is the one choice of three samples per pixel
/// (channelCount()): a colour grid's R, G and B from one decode of each image.
enum class ChannelChoice { Auto, R, G, B, A, Luma, Rgb };

inline constexpr core::NameTable<ChannelChoice, 7> kChannelNames{"channel",
                                                                 "channel",
                                                                 {{{ChannelChoice::Auto, "auto"},
                                                                   {ChannelChoice::R, "r"},
                                                                   {ChannelChoice::G, "g"},
                                                                   {ChannelChoice::B, "b"},
                                                                   {ChannelChoice::A, "a"},
                                                                   {ChannelChoice::Luma, "luma"},
                                                                   {ChannelChoice::Rgb, "rgb"}}}};

/// Samples per pixel that @a channel reads: 3 for Rgb, 1 for the others.
constexpr int channelCount(ChannelChoice channel) {
    return channel == ChannelChoice::Rgb ? 3 : 1;
}

class ImageFile {
public:
    /// Opens @a path and reads its header. Throws scanvdb::Error naming the file when it is
    /// missing, not an image OIIO can read, or has no channel @a channel.
    ImageFile(const std::string& path, ChannelChoice channel);
    ~ImageFile();
    ImageFile(ImageFile&&) noexcept;
    ImageFile& operator=(ImageFile&&) noexcept;

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    SampleType type() const { return mType; }
    const std::string& path() const { return mPath; }

    /// Reads rows [y0, y0 + rows) (row 0 = top of the image) of the chosen channel into
    /// @a out (rows * width floats, row-major, top row first; for Rgb, three such planes, R
    /// then G then B). Throws scanvdb::Error on a truncated or corrupt file.
    void readRows(int y0, int rows, float* out);
    /// The same rows as bytes, for an 8-bit image not read as luma (whose samples are whole
    /// numbers 0-255). Throws std::logic_error for any other.
    void readRows(int y0, int rows, std::uint8_t* out);

private:
    /// Decodes rows [y0, y0 + rows) of the channels read, interleaved, in the stored type, into
    /// this file's scratch buffer, and returns it.
    const unsigned char* decodeRows(int y0, int rows);

    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::string mPath;
    int mWidth = 0, mHeight = 0;
    SampleType mType = SampleType::UInt8;
};

} // namespace scanvdb::io
