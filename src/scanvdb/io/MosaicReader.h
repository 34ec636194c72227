#pragma once

/// @file MosaicReader.h
/// @brief A slice mosaic: N slices tiled as equal tiles in one image, row-major from the
/// top-left (e.g. 100 slices of 256x256 in one texture, docs/ORIGINS.md).

#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/VolumeSource.h>

#include <vector>

namespace scanvdb::io {

struct MosaicLayout {
    int tileWidth = 0, tileHeight = 0; ///< --tile WxH (0: derive from columns/rows)
    int columns = 0, rows = 0;         ///< --tiles COLSxROWS (0: derive from the tile size)
    int slices = 0;                    ///< --slices N (0: every tile)
    int gutter = 0;                    ///< pixels between adjacent tiles
};

/// Resolves @a requested against an image of @a width x @a height: exactly one of tile size
/// or tile counts must be given; tiles and gutters must cover the image exactly (a trailing
/// gutter after the last column/row is accepted). Throws scanvdb::Error naming @a path.
MosaicLayout resolveMosaicLayout(const MosaicLayout& requested, int width, int height,
                                 const std::string& path);

class MosaicReader : public VolumeSource {
public:
    MosaicReader(const std::string& path, const MosaicLayout& layout, ChannelChoice channel);

    const VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mImage.path(); }
    const MosaicLayout& layout() const { return mLayout; }

    void readSlices(int k0, int count, float* out) override;

private:
    /// Makes mBand hold tile row @a tileRow (its tileHeight image rows).
    void loadTileRow(int tileRow);

    ImageFile mImage;
    MosaicLayout mLayout;
    VolumeInfo mInfo;
    std::vector<float> mBand; ///< one row of tiles, the image's full width (a plane per channel)
    int mBandRow = -1;
};

} // namespace scanvdb::io
