/// @file TileSpans.cpp
/// @brief The boxes of the blocks that may reach the iso-value, drawn into image tiles.

#include <scanvdb/render/TileSpans.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace scanvdb::render {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Widening of each box, in voxels, and of its drawing, in pixels: far beyond the rounding of
/// the corners' mapping, so that a ray grazing a box's edge still sees it.
constexpr double kBoxPad = 1e-2, kPixelPad = 0.5;
} // namespace

TileSpans::TileSpans(const VolumeScene& scene, const Camera& camera, float iso) {
    mTilesX = (camera.width() + kTile - 1) / kTile;
    mTilesY = (camera.height() + kTile - 1) / kTile;
    const std::size_t n = std::size_t(mTilesX) * std::size_t(mTilesY);
    mT0.assign(n, kInf);
    mT1.assign(n, -kInf);
    mCos.assign(n, 1.0);
    if (camera.projection() == Projection::Perspective) {
        // A ray's parameter is its distance from the eye, its depth that times the cosine to
        // the view direction: least at a corner of the tile.
        for (int ty = 0; ty < mTilesY; ++ty)
            for (int tx = 0; tx < mTilesX; ++tx) {
                double c = 1.0;
                for (int k = 0; k < 4; ++k) {
                    const double x = std::min((tx + (k & 1)) * kTile, camera.width());
                    const double y = std::min((ty + (k >> 1)) * kTile, camera.height());
                    c = std::min(c, camera.ray(x, y).dir().dot(camera.forward()));
                }
                mCos[std::size_t(ty) * mTilesX + tx] = c;
            }
    }
    scene.visitRangeBoxes([&](const openvdb::CoordBBox& box, const VolumeScene::Range& range) {
        if (range.max >= iso)
            draw(scene, camera, box);
    });
}

void TileSpans::draw(const VolumeScene& scene, const Camera& camera,
                     const openvdb::CoordBBox& box) {
    const auto& xform = scene.grid().transform();
    // Only the part inside the active box widened by half a voxel: the march clips its rays
    // to that (IsoIntersector::intersect()), so nothing beyond it is ever sampled.
    const openvdb::CoordBBox active = scene.indexBounds();
    openvdb::Vec3d lo, hi;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(double(box.min()[a]), active.min()[a] - 0.5) - kBoxPad;
        hi[a] = std::min(double(box.max()[a]) + 1.0, active.max()[a] + 0.5) + kBoxPad;
        if (!(lo[a] <= hi[a]))
            return;
    }
    ++mBoxes;
    double zMin = kInf, zMax = -kInf;
    double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
    bool everywhere = false;
    for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d w = xform.indexToWorld(openvdb::Vec3d(
            c & 4 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 1 ? hi.z() : lo.z()));
        const double z = (w - camera.eye()).dot(camera.forward());
        zMin = std::min(zMin, z);
        zMax = std::max(zMax, z);
        double x, y;
        if (!camera.worldToRaster(w, x, y)) {
            everywhere = true; // a corner at or behind the eye: the box may cover any pixel
            continue;
        }
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
    }
    if (!(zMax >= 0.0))
        return; // wholly behind the eye (or its plane): no ray reaches it
    int tx0 = 0, tx1 = mTilesX - 1, ty0 = 0, ty1 = mTilesY - 1;
    if (!everywhere) {
        // Pixels whose centre (i + 0.5) lies in the drawing widened by kPixelPad.
        auto first = [](double v, int tiles) {
            const double i = std::floor(v - kPixelPad - 0.5);
            return int(std::clamp(std::floor(i / kTile), 0.0, double(tiles)));
        };
        auto last = [](double v, int tiles) {
            const double i = std::ceil(v + kPixelPad - 0.5);
            return int(std::clamp(std::floor(i / kTile), -1.0, double(tiles - 1)));
        };
        tx0 = first(x0, mTilesX);
        tx1 = last(x1, mTilesX);
        ty0 = first(y0, mTilesY);
        ty1 = last(y1, mTilesY);
    }
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
            const std::size_t i = std::size_t(ty) * mTilesX + tx;
            mT0[i] = std::min(mT0[i], zMin);
            mT1[i] = std::max(mT1[i], zMax);
        }
}

std::optional<openvdb::math::Ray<double>::TimeSpan> TileSpans::span(double x, double y) const {
    const int tx = std::clamp(int(std::floor(x / kTile)), 0, mTilesX - 1);
    const int ty = std::clamp(int(std::floor(y / kTile)), 0, mTilesY - 1);
    const std::size_t i = std::size_t(ty) * mTilesX + tx;
    if (!(mT0[i] <= mT1[i]))
        return std::nullopt;
    // Depth bounds the parameter from below (t >= depth for any ray of the image), and the
    // depth over the least cosine of the tile's rays bounds it from above.
    return openvdb::math::Ray<double>::TimeSpan(std::max(0.0, mT0[i]), mT1[i] / mCos[i]);
}

std::size_t TileSpans::emptyTiles() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < mT0.size(); ++i)
        n += mT0[i] <= mT1[i] ? 0 : 1;
    return n;
}

} // namespace scanvdb::render
