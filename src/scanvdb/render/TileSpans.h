#pragma once

/// @file TileSpans.h
/// @brief Per frame and iso-value: for each square tile of the image, the stretch of the ray
/// parameter within which its rays can meet a block that may hold the iso-value.
///
/// The iso march skips every block whose value range lies below the iso-value, one DDA step at
/// a time. Most rays of a picture start in air and many never meet a block worth marching;
/// drawing those blocks' boxes into the tiles of the image once per frame lets a ray of a tile
/// that none covers miss at once, and the others begin their walk just before the nearest box
/// of their tile and end it just after the farthest. The march skips only blocks it would
/// have skipped itself, so hits are the same (IsoIntersector::intersect()).

#include <scanvdb/render/Camera.h>
#include <scanvdb/render/VolumeScene.h>

#include <openvdb/math/Ray.h>

#include <optional>
#include <vector>

namespace scanvdb::render {

/// @warning Construction reads the scene's tables built so far (VolumeScene::visitRangeBoxes());
/// once built, a TileSpans is read-only and may be shared by any number of threads.
class TileSpans {
public:
    /// Pixels per edge of a tile.
    static constexpr int kTile = 8;

    /// Draws every box of @a scene whose range reaches @a iso (range.max >= iso: blocks the
    /// march walks, and those wholly above it, which a ray may start in) into the tiles of
    /// @a camera's image.
    TileSpans(const VolumeScene& scene, const Camera& camera, float iso);

    /// The world ray parameters between which a ray through raster position (@a x, @a y) can
    /// meet such a box (conservative: a box drawn into a tile covers all of it), or nullopt when
    /// no box reaches the pixel's tile.
    std::optional<openvdb::math::Ray<double>::TimeSpan> span(double x, double y) const;

    /// Boxes drawn, and tiles that no box reaches (--stats).
    std::size_t boxes() const { return mBoxes; }
    std::size_t emptyTiles() const;

private:
    void draw(const VolumeScene& scene, const Camera& camera, const openvdb::CoordBBox& box);

    int mTilesX = 0, mTilesY = 0;
    /// Per tile (row-major): the nearest and farthest ray parameter of its boxes (t0 > t1:
    /// none), and the least cosine between its rays and the view direction.
    std::vector<double> mT0, mT1, mCos;
    std::size_t mBoxes = 0;
};

} // namespace scanvdb::render
