#include <scanvdb/io/MosaicReader.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/Memory.h>

#include <algorithm>
#include <cstring>

namespace scanvdb::io {

namespace {

/// Tiles of @a tile pixels with @a gutter between them fill @a extent either exactly or with
/// one trailing gutter. Returns the count, or 0 when they do not fit.
int countTiles(int extent, int tile, int gutter) {
    if (tile <= 0)
        return 0;
    const int pitch = tile + gutter;
    if ((extent + gutter) % pitch == 0)
        return (extent + gutter) / pitch;
    if (extent % pitch == 0)
        return extent / pitch;
    return 0;
}

/// The tile size when @a count tiles with gutters fill @a extent; 0 when none does.
int tileSizeFor(int extent, int count, int gutter) {
    if (count <= 0)
        return 0;
    if ((extent - (count - 1) * gutter) % count == 0 && extent - (count - 1) * gutter > 0)
        return (extent - (count - 1) * gutter) / count;
    if ((extent - count * gutter) % count == 0 && extent - count * gutter > 0)
        return (extent - count * gutter) / count;
    return 0;
}

} // namespace

MosaicLayout resolveMosaicLayout(const MosaicLayout& requested, int width, int height,
                                 const std::string& path) {
    MosaicLayout l = requested;
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    if (l.gutter < 0)
        throw Error(path, "gutter must not be negative");
    const bool bySize = l.tileWidth > 0 || l.tileHeight > 0;
    const bool byCount = l.columns > 0 || l.rows > 0;
    if (bySize == byCount)
        throw ParameterError("mosaic", "give exactly one of a tile size and a tile grid", path);
    if (bySize) {
        if (l.tileWidth <= 0 || l.tileHeight <= 0)
            throw Error(path, "tile size must be positive");
        l.columns = countTiles(width, l.tileWidth, l.gutter);
        l.rows = countTiles(height, l.tileHeight, l.gutter);
        if (l.columns == 0 || l.rows == 0)
            throw Error(path, "tile size " + std::to_string(l.tileWidth) + "x" +
                                  std::to_string(l.tileHeight) + " with gutter " +
                                  std::to_string(l.gutter) + " does not divide the " + size +
                                  " image");
    } else {
        if (l.columns <= 0 || l.rows <= 0)
            throw Error(path, "tile counts must be positive");
        l.tileWidth = tileSizeFor(width, l.columns, l.gutter);
        l.tileHeight = tileSizeFor(height, l.rows, l.gutter);
        if (l.tileWidth == 0 || l.tileHeight == 0)
            throw Error(path, std::to_string(l.columns) + "x" + std::to_string(l.rows) +
                                  " tiles with gutter " + std::to_string(l.gutter) +
                                  " do not divide the " + size + " image");
    }
    const int tiles = l.columns * l.rows;
    if (l.slices < 0)
        throw Error(path, "slice count must be positive");
    if (l.slices == 0)
        l.slices = tiles;
    if (l.slices > tiles)
        throw Error(path, std::to_string(l.slices) + " slices requested but the image holds only " +
                              std::to_string(tiles) + " tiles (" + std::to_string(l.columns) + "x" +
                              std::to_string(l.rows) + ")");
    return l;
}

MosaicReader::MosaicReader(const std::string& path, const MosaicLayout& layout,
                           ChannelChoice channel)
    : mImage(path, channel) {
    mLayout = resolveMosaicLayout(layout, mImage.width(), mImage.height(), path);
    // One row of tiles is held at a time, as floats plus the decoder's scratch copy.
    core::requireMemory(double(mLayout.tileHeight) * double(mImage.width()) * 16.0 *
                            channelCount(channel),
                        "a row of " + std::to_string(mImage.width()) + "x" +
                            std::to_string(mLayout.tileHeight) + " pixels of tiles",
                        path, "mosaic");
    mInfo.nx = mLayout.tileWidth;
    mInfo.ny = mLayout.tileHeight;
    mInfo.nz = mLayout.slices;
    mInfo.type = mImage.type();
    mInfo.channels = channelCount(channel);
    mInfo.format = "mosaic";
    mInfo.description = std::to_string(mLayout.columns) + "x" + std::to_string(mLayout.rows) +
                        " tiles of " + std::to_string(mLayout.tileWidth) + "x" +
                        std::to_string(mLayout.tileHeight) + ", gutter " +
                        std::to_string(mLayout.gutter);
}

void MosaicReader::loadTileRow(int tileRow) {
    if (tileRow == mBandRow)
        return;
    const int th = mLayout.tileHeight;
    mBand.resize(std::size_t(th) * std::size_t(mImage.width()) * std::size_t(mInfo.channels));
    mImage.readRows(tileRow * (th + mLayout.gutter), th, mBand.data());
    mBandRow = tileRow;
}

void MosaicReader::readSlices(int k0, int count, float* out) {
    const int tw = mLayout.tileWidth, th = mLayout.tileHeight, w = mImage.width();
    const std::size_t bandPlane = std::size_t(th) * std::size_t(w);
    for (int s = k0; s < k0 + count; ++s) {
        if (s < 0 || s >= mInfo.nz)
            throw Error(path(), "slice " + std::to_string(s) + " out of range");
        loadTileRow(s / mLayout.columns);
        const int x0 = (s % mLayout.columns) * (tw + mLayout.gutter);
        for (int c = 0; c < mInfo.channels; ++c) {
            float* slice =
                out + (std::size_t(s - k0) * std::size_t(mInfo.channels) + std::size_t(c)) *
                          mInfo.sliceVoxels();
            for (int row = 0; row < th; ++row) {
                // Image row 0 is the top: it becomes j = ny - 1 so the slice stays upright.
                const float* src = mBand.data() + std::size_t(c) * bandPlane +
                                   std::size_t(row) * std::size_t(w) + std::size_t(x0);
                std::memcpy(slice + std::size_t(th - 1 - row) * tw, src, sizeof(float) * tw);
            }
        }
    }
}

} // namespace scanvdb::io
