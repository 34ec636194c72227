/// @file TileSpansTest.cpp
/// @brief The tile bounds of the iso march against a direct computation, and the render with
/// them against the render without.
///
/// The truth for the bounds is each ray's own crossing of each box that the scene reports
/// (VolumeScene::visitRangeBoxes()) with a range reaching iso, by the slab test in index
/// space: a tile's span must hold every such crossing of every ray through its pixels. The
/// render with bounds must give the same picture, depth and normals as the render without,
/// to the bit, on the cases where skipping could go wrong: rays that start inside the surface
/// (a camera in the volume, a cut-open face), a perspective eye among the boxes, an oblique
/// grid, an iso-value at the background, and a first frame with no tables built.

#include <scanvdb/render/Renderer.h>
#include <scanvdb/render/TileSpans.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include "support/TestGrids.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class TileSpansTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// Two Gaussian blobs 32 voxels apart (empty space between and around them), on an identity
/// transform or on a rotated one with voxels of 1 x 0.7 x 1.3.
openvdb::FloatGrid::Ptr twoBlobs(bool oblique) {
    auto grid = scanvdb::test::blobAndCopy(32);
    if (oblique) {
        auto xform = openvdb::math::Transform::createLinearTransform(1.0);
        xform->preScale(Vec3d(1.0, 0.7, 1.3));
        xform->postRotate(0.4, openvdb::math::Z_AXIS);
        xform->postRotate(-0.3, openvdb::math::X_AXIS);
        xform->postTranslate(Vec3d(5.0, -3.0, 2.0));
        grid->setTransform(xform);
    }
    return grid;
}

struct View {
    std::string name;
    CameraSettings settings;
    /// Put the (perspective) eye at the first blob's centre, inside the surface.
    bool eyeInside = false;
};

std::vector<View> views() {
    std::vector<View> out;
    CameraSettings ortho;
    ortho.width = ortho.height = 48;
    ortho.azimuthDeg = 30;
    ortho.elevationDeg = 20;
    out.push_back({"ortho", ortho});
    CameraSettings persp = ortho;
    persp.projection = Projection::Perspective;
    persp.azimuthDeg = -50;
    out.push_back({"persp", persp});
    CameraSettings inside = persp;
    inside.fovDeg = 100;
    out.push_back({"eye-inside", inside, true});
    return out;
}

Camera makeCamera(const VolumeScene& scene, const View& v) {
    CameraSettings cs = v.settings;
    if (v.eyeInside) {
        cs.eye = scene.grid().transform().indexToWorld(Vec3d(12.0, 12.0, 12.0));
        cs.lookAt = scene.grid().transform().indexToWorld(Vec3d(44.0, 44.0, 44.0));
    }
    return Camera(cs, scene.worldBounds());
}

/// Checks every pixel ray of @a camera against every box reaching @a iso, within the active
/// box widened by half a voxel (all that the march samples); returns how many ray-box
/// crossings lie outside their tile's span (the test wants none) and counts the crossings
/// into @a crossings.
int spansMissingACrossing(const VolumeScene& scene, const Camera& camera, float iso,
                          const TileSpans& spans, long& crossings) {
    std::vector<openvdb::CoordBBox> boxes;
    scene.visitRangeBoxes([&](const openvdb::CoordBBox& box, const VolumeScene::Range& r) {
        if (r.max >= iso)
            boxes.push_back(box);
    });
    const auto& xform = scene.grid().transform();
    int bad = 0;
    for (int y = 0; y < camera.height(); ++y)
        for (int x = 0; x < camera.width(); ++x) {
            const Ray ray = camera.ray(x + 0.5, y + 0.5);
            const Vec3d o = xform.worldToIndex(ray.eye());
            const Vec3d d = xform.baseMap()->applyInverseJacobian(ray.dir());
            const auto span = spans.span(x + 0.5, y + 0.5);
            for (const openvdb::CoordBBox& b : boxes) {
                double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
                const openvdb::CoordBBox active = scene.indexBounds();
                for (int a = 0; a < 3 && t0 <= t1; ++a) {
                    const double lo = std::max(double(b.min()[a]), active.min()[a] - 0.5);
                    const double hi = std::min(b.max()[a] + 1.0, active.max()[a] + 0.5);
                    if (lo > hi) {
                        t1 = -1.0; // the box lies outside what the march samples
                        continue;
                    }
                    if (d[a] == 0.0) {
                        if (o[a] < lo || o[a] > hi)
                            t1 = -1.0;
                        continue;
                    }
                    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
                    if (ta > tb)
                        std::swap(ta, tb);
                    t0 = std::max(t0, ta);
                    t1 = std::min(t1, tb);
                }
                if (!(t0 <= t1))
                    continue;
                ++crossings;
                const double tol = 1e-9 * (1.0 + std::abs(t1));
                if (!span || span->t0 > t0 + tol || span->t1 < t1 - tol)
                    ++bad;
            }
        }
    return bad;
}

/// Renders @a scene through @a camera with and without tile spans and expects the same
/// picture, depth, normals and values to the bit, the same hits and samples; returns the
/// block steps of each.
void expectSameRender(const VolumeScene& scene, const Camera& camera, float iso,
                      const std::string& what, std::uint64_t* stepsWith = nullptr,
                      std::uint64_t* stepsWithout = nullptr) {
    RenderSettings s;
    s.mode = Mode::Phong;
    s.iso.iso = iso;
    s.tileSize = 8;
    RenderStats with, without;
    const Film a = renderImage(scene, camera, s, &with);
    s.tileSpans = false;
    const Film b = renderImage(scene, camera, s, &without);
    const std::size_t n = a.pixelCount();
    ASSERT_EQ(n, b.pixelCount());
    EXPECT_EQ(std::memcmp(a.rgba(), b.rgba(), n * 4 * sizeof(float)), 0) << what;
    EXPECT_EQ(std::memcmp(a.z(), b.z(), n * sizeof(float)), 0) << what;
    EXPECT_EQ(std::memcmp(a.n(), b.n(), n * 3 * sizeof(float)), 0) << what;
    EXPECT_EQ(std::memcmp(a.value(), b.value(), n * sizeof(float)), 0) << what;
    EXPECT_EQ(with.hits, without.hits) << what;
    EXPECT_EQ(with.enteredInside, without.enteredInside) << what;
    EXPECT_EQ(with.samples, without.samples) << what;
    EXPECT_EQ(with.hitSamples, without.hitSamples) << what;
    EXPECT_EQ(without.skippedRays, 0u) << what;
    // A skipped ray is a miss that took no sample.
    EXPECT_LE(with.skippedRays + without.hits, without.rays) << what;
    EXPECT_LE(with.march.blockSteps, without.march.blockSteps) << what;
    if (stepsWith)
        *stepsWith = with.march.blockSteps;
    if (stepsWithout)
        *stepsWithout = without.march.blockSteps;
}

} // namespace

TEST_F(TileSpansTest, EachTileSpanHoldsEveryCrossingOfItsRaysWithABoxThatReachesIso) {
    for (bool oblique : {false, true}) {
        for (const View& v : views()) {
            const VolumeScene scene(twoBlobs(oblique));
            const Camera camera = makeCamera(scene, v);
            const float iso = 0.3f;
            for (bool built : {false, true}) {
                const std::string what =
                    v.name + (oblique ? " oblique" : "") + (built ? " built" : " first");
                if (built) {
                    RenderSettings s;
                    s.iso.iso = iso;
                    renderImage(scene, camera, s); // builds the tables where rays go
                }
                const TileSpans spans(scene, camera, iso);
                long crossings = 0;
                EXPECT_EQ(spansMissingACrossing(scene, camera, iso, spans, crossings), 0) << what;
                EXPECT_GT(crossings, 0) << what;
                EXPECT_GT(spans.boxes(), 0u) << what;
                // The ortho view from outside sees air around and between the blobs: once
                // the tables exist, some tiles must be known empty.
                if (built && !v.eyeInside && v.settings.projection == Projection::Orthographic) {
                    EXPECT_GT(spans.emptyTiles(), 0u) << what;
                }
            }
        }
    }
}

TEST_F(TileSpansTest, TheRenderIsTheSameWithAndWithoutThem) {
    for (bool oblique : {false, true}) {
        for (const View& v : views()) {
            for (float iso : {0.3f, 0.02f}) {
                const VolumeScene scene(twoBlobs(oblique));
                const Camera camera = makeCamera(scene, v);
                const std::string what =
                    v.name + (oblique ? " oblique" : "") + " iso " + std::to_string(iso);
                std::uint64_t with = 0, without = 0;
                expectSameRender(scene, camera, iso, what + " first frame");
                expectSameRender(scene, camera, iso, what + " second frame", &with, &without);
                if (!v.eyeInside && iso > 0.1f) {
                    EXPECT_LT(with, without) << what << ": the spans skipped nothing";
                }
            }
        }
    }
}

TEST_F(TileSpansTest, RaysThatStartInsideTheSurfaceStillHitWhereTheyStart) {
    // Iso at the background: every block reaches it and every ray enters inside.
    {
        const VolumeScene scene(twoBlobs(false));
        const Camera camera = makeCamera(scene, views()[0]);
        expectSameRender(scene, camera, 0.f, "iso at the background");
    }
    // A ramp along x cut open by the box: seen from +x, rays enter where it is above iso (at
    // the box face, half a voxel out, the trilinear value is 0.5: the last voxel and the
    // background).
    auto ramp = openvdb::FloatGrid::create(0.f);
    auto acc = ramp->getAccessor();
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j)
            for (int k = 0; k < 24; ++k)
                acc.setValueOn(Coord(i, j, k), float(i) / 23.f);
    const VolumeScene scene(ramp);
    for (double azimuth : {90.0, -90.0, 10.0}) {
        CameraSettings cs;
        cs.width = cs.height = 32;
        cs.azimuthDeg = azimuth;
        const Camera camera(cs, scene.worldBounds());
        RenderSettings s;
        s.iso.iso = 0.4f;
        RenderStats st;
        renderImage(scene, camera, s, &st);
        if (azimuth == 90.0) {
            EXPECT_GT(st.enteredInside, 0u); // the case is what it claims to be
        }
        expectSameRender(scene, camera, 0.4f, "ramp azimuth " + std::to_string(azimuth));
    }
}
