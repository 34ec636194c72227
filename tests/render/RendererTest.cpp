/// @file RendererTest.cpp
/// @brief Each render mode against an independent truth: slices against the voxels, x-ray
/// against a direct sum, MIP against a direct maximum, the blob's iso render against its
/// known sphere; the same picture for any thread count; and a render builds the per-grid data
/// only where its rays reach.

#include <scanvdb/core/Error.h>
#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Filter.h>
#include <scanvdb/render/Renderer.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include "support/TestGrids.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace scanvdb::render;
using openvdb::Coord;

namespace {

class RendererTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// Random values in [0, 1) at every voxel of [0, dims-1], voxel size @a voxel.
openvdb::FloatGrid::Ptr randomGrid(const Coord& dims, const openvdb::Vec3d& voxel) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    return scanvdb::analysis::sampleField([&](const openvdb::Vec3d&) { return u(rng); }, dims,
                                          scanvdb::analysis::scaleTranslate(voxel, {3, -2, 1}));
}

/// A Gaussian blob of radius 5 centred in a 25^3 box.
openvdb::FloatGrid::Ptr blob() {
    return scanvdb::analysis::makeGaussianBlob(5.0, {12, 12, 12}, Coord(25));
}

/// A square orthographic view of @a scene from @a azimuth and @a elevation (degrees).
Camera blobCamera(const VolumeScene& scene, int size, double azimuth, double elevation) {
    CameraSettings cs;
    cs.width = cs.height = size;
    cs.azimuthDeg = azimuth;
    cs.elevationDeg = elevation;
    return Camera(cs, scene.worldBounds());
}

} // namespace

TEST_F(RendererTest, SliceEqualsTheVoxels) {
    const Coord dims(7, 5, 3);
    auto grid = randomGrid(dims, {1.0, 2.0, 3.0});
    const VolumeScene scene(grid);
    const Camera camera(CameraSettings{}, scene.worldBounds());
    auto acc = grid->getConstAccessor();
    RenderSettings s;
    s.mode = Mode::Slice;

    s.slice.axis = 2;
    s.slice.index = 1;
    Film z = renderImage(scene, camera, s);
    ASSERT_EQ(z.width(), 7);
    ASSERT_EQ(z.height(), 5);
    EXPECT_DOUBLE_EQ(z.pixelAspect(), 0.5); // 1 wide by 2 tall voxels
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            EXPECT_EQ(z.value(x, y), acc.getValue(Coord(x, 4 - y, 1))); // +y up
            ASSERT_TRUE(z.hit(x, y));
        }

    s.slice.axis = 0;
    s.slice.index.reset();
    s.slice.at = grid->transform().indexToWorld(Coord(5, 0, 0)).x() + 0.3;
    Film xs = renderImage(scene, camera, s);
    ASSERT_EQ(xs.width(), 5);
    ASSERT_EQ(xs.height(), 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
            EXPECT_EQ(xs.value(x, y), acc.getValue(Coord(5, x, 2 - y)));

    // Grey = value over the range, stored so that the sRGB encoding is linear in the value.
    const float g = (z.value(3, 2) - scene.minValue()) / (scene.maxValue() - scene.minValue());
    EXPECT_NEAR(linearToSrgb(z.rgba(3, 2)[0]), g, 1e-5);

    s.slice.at.reset();
    s.slice.index = 3;
    s.slice.axis = 2;
    EXPECT_THROW(renderImage(scene, camera, s), scanvdb::Error);
}

TEST_F(RendererTest, XRayIsTheDirectSumAndMipTheMax) {
    // Anisotropic along the view (y) only, so that square pixels meet voxel centres.
    const Coord dims(6, 5, 4);
    const double dy = 2.5;
    auto grid = randomGrid(dims, {1.0, dy, 1.0});
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = 6;
    cs.height = 4;
    cs.frame = 6.0; // one pixel per voxel column, through the voxel centres
    const Camera camera(cs, scene.worldBounds());
    RenderSettings s;
    s.iso.step = 1.0;
    auto acc = grid->getConstAccessor();

    s.mode = Mode::XRay;
    RenderStats stats;
    const Film xray = renderImage(scene, camera, s, &stats);
    s.mode = Mode::Mip;
    const Film mip = renderImage(scene, camera, s);
    EXPECT_EQ(stats.rays, 24u);
    float peak = 0.f;
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 6; ++x) {
            double sum = 0.0;
            float mx = -1.f;
            for (int j = 0; j < 5; ++j) {
                const float v = acc.getValue(Coord(x, j, 3 - y));
                sum += v * dy;
                mx = std::max(mx, v);
            }
            EXPECT_NEAR(xray.value(x, y), sum, 1e-5 * sum);
            EXPECT_NEAR(mip.value(x, y), mx, 1e-6);
            peak = std::max(peak, xray.value(x, y));
        }
    }
    // Display: normalised by the image maximum.
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x)
            EXPECT_NEAR(linearToSrgb(xray.rgba(x, y)[0]), xray.value(x, y) / peak, 1e-5);
}

TEST_F(RendererTest, MipSkipsOnlyBlocksThatCannotRaiseItsMaximum) {
    // Noise under a bright layer at one face (x >= 34 of 0..39): seen from that face, every
    // block behind the layer cannot raise the maximum, and the MIP skips it; seen from the
    // other faces it must still find the layer. The truth is the maximum over every step of
    // the ray, each sampled with the filter's own trilinear (the march's steps: the voxel
    // cells' box, at most --step apart).
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 0.2);
    auto grid = scanvdb::analysis::sampleField(
        [&](const openvdb::Vec3d& w) { return u(rng) + 0.8 / (1.0 + std::exp(34.0 - w.x())); },
        Coord(40), scanvdb::analysis::scaleTranslate({1, 1, 1}));
    const VolumeScene scene(grid);
    const auto acc = grid->getConstAccessor();
    RenderSettings s;
    s.mode = Mode::Mip;
    s.iso.step = 0.5;
    double mostSkipped = 0.0;
    for (const double azimuth : {90.0, -90.0, 0.0, 35.0}) {
        CameraSettings cs;
        cs.width = cs.height = 48;
        cs.azimuthDeg = azimuth;
        cs.elevationDeg = azimuth == 35.0 ? 25.0 : 0.0;
        cs.projection = azimuth == 0.0 ? Projection::Perspective : Projection::Orthographic;
        const Camera camera(cs, scene.worldBounds());
        RenderStats stats;
        const Film mip = renderImage(scene, camera, s, &stats);
        std::uint64_t steps = 0;
        int hits = 0;
        for (int y = 0; y < cs.height; ++y) {
            for (int x = 0; x < cs.width; ++x) {
                const Ray world = camera.ray(x + 0.5, y + 0.5);
                const auto& xform = grid->transform();
                const openvdb::Vec3d eye = xform.worldToIndex(world.eye());
                const openvdb::Vec3d dir = xform.worldToIndex(world.eye() + world.dir()) - eye;
                const Ray ray(eye, dir, 0.0, std::numeric_limits<double>::max());
                const openvdb::CoordBBox ib = scene.indexBounds();
                const openvdb::math::BBox<openvdb::Vec3d> cells(
                    ib.min().asVec3d() - openvdb::Vec3d(0.5),
                    ib.max().asVec3d() + openvdb::Vec3d(0.5));
                double t0, t1;
                if (!ray.intersects(cells, t0, t1) || !(t1 > t0)) {
                    EXPECT_FALSE(mip.hit(x, y)) << x << "," << y;
                    continue;
                }
                const int n =
                    std::max(1, int(std::ceil((t1 - t0) * dir.length() / s.iso.step - 1e-9)));
                const double dt = (t1 - t0) / n;
                float want = -std::numeric_limits<float>::max();
                for (int k = 0; k < n; ++k)
                    want = std::max(want, sampleValue(FilterKind::Linear, acc,
                                                      eye + dir * (t0 + (k + 0.5) * dt)));
                steps += std::uint64_t(n);
                ++hits;
                ASSERT_TRUE(mip.hit(x, y)) << x << "," << y;
                ASSERT_EQ(mip.value(x, y), want) << x << "," << y << " azimuth " << azimuth;
            }
        }
        EXPECT_GT(hits, 500) << azimuth;
        // --stats counts the samples taken.
        EXPECT_LE(stats.samples, steps);
        mostSkipped = std::max(mostSkipped, 1.0 - double(stats.samples) / double(steps));
    }
    // The view from the layer's side skipped most of what lies behind it.
    EXPECT_GT(mostSkipped, 0.5);
}

TEST_F(RendererTest, SamePictureForOneAndTwoThreads) {
    const VolumeScene scene(blob());
    const Camera camera = blobCamera(scene, 64, 30, 20);
    for (Mode mode : {Mode::Phong, Mode::XRay}) {
        RenderSettings s;
        s.mode = mode;
        s.tileSize = 8;
        Film one, two;
        RenderStats st1, st2;
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
            one = renderImage(scene, camera, s, &st1);
        }
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
            two = renderImage(scene, camera, s, &st2);
        }
        ASSERT_EQ(one.pixelCount(), two.pixelCount());
        EXPECT_EQ(std::memcmp(one.rgba(), two.rgba(), one.pixelCount() * 4 * sizeof(float)), 0);
        EXPECT_EQ(std::memcmp(one.n(), two.n(), one.pixelCount() * 3 * sizeof(float)), 0);
        EXPECT_EQ(st1.samples, st2.samples);
        EXPECT_EQ(st1.hits, st2.hits);
    }
}

TEST_F(RendererTest, LeavingOutTheAovPlanesChangesNoColourValueOrHit) {
    const VolumeScene scene(blob());
    const Camera camera = blobCamera(scene, 48, 40, 15);
    for (Mode mode : {Mode::Phong, Mode::Normals, Mode::XRay, Mode::Mip}) {
        RenderSettings s;
        s.mode = mode;
        const Film full = renderImage(scene, camera, s);
        s.aovs = false;
        const Film lean = renderImage(scene, camera, s);
        ASSERT_TRUE(full.hasAovs());
        ASSERT_FALSE(lean.hasAovs());
        ASSERT_EQ(full.pixelCount(), lean.pixelCount());
        EXPECT_EQ(std::memcmp(full.rgba(), lean.rgba(), full.pixelCount() * 4 * sizeof(float)), 0)
            << kModeNames.name(mode);
        EXPECT_EQ(std::memcmp(full.value(), lean.value(), full.pixelCount() * sizeof(float)), 0);
        EXPECT_EQ(full.hitCount(), lean.hitCount());
        EXPECT_GT(full.hitCount(), 0u) << kModeNames.name(mode);
    }
}

TEST_F(RendererTest, BlobIsoRenderIsItsSphere) {
    const double sigma = 6.0;
    const float iso = 0.5f;
    const openvdb::Vec3d centreIndex(16, 16, 16);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, centreIndex, Coord(33));
    const VolumeScene scene(grid);
    const double radius = scanvdb::analysis::gaussianBlobRadius(sigma, iso);
    const openvdb::Vec3d centre = scanvdb::analysis::gaussianBlobCentre(centreIndex);

    CameraSettings cs;
    cs.width = cs.height = 160;
    cs.frame = 32.0; // 0.2 world units per pixel
    cs.azimuthDeg = 40;
    cs.elevationDeg = -25;
    const Camera camera(cs, scene.worldBounds());
    for (Mode mode : {Mode::Iso, Mode::Normals, Mode::Phong}) {
        RenderSettings s;
        s.mode = mode;
        s.iso.iso = iso;
        RenderStats stats;
        const Film film = renderImage(scene, camera, s, &stats);
        const double pixelArea = 0.2 * 0.2;
        const double disc = M_PI * radius * radius / pixelArea;
        EXPECT_NEAR(double(film.hitCount()), disc, 0.02 * disc) << kModeNames.name(mode);
        EXPECT_EQ(stats.hits, film.hitCount());
        EXPECT_EQ(stats.zeroGradients, 0u);
        double maxRadiusErr = 0.0, minNormalDot = 1.0;
        for (int y = 0; y < film.height(); ++y) {
            for (int x = 0; x < film.width(); ++x) {
                if (!film.hit(x, y))
                    continue;
                const PixelSample p = film.get(x, y);
                const openvdb::Vec3d pw(p.p[0], p.p[1], p.p[2]);
                maxRadiusErr = std::max(maxRadiusErr, std::abs((pw - centre).length() - radius));
                // Z is the distance along the ray to P.
                const openvdb::Vec3d back = camera.pixelRay(x, y)(p.z);
                EXPECT_NEAR((back - pw).length(), 0.0, 1e-3);
                if (mode != Mode::Iso) {
                    const openvdb::Vec3d n(p.n[0], p.n[1], p.n[2]);
                    minNormalDot = std::min(minNormalDot, n.dot((pw - centre).unitSafe()));
                }
            }
        }
        EXPECT_LT(maxRadiusErr, 0.02) << kModeNames.name(mode);
        if (mode != Mode::Iso) {
            EXPECT_GT(minNormalDot, 0.99) << kModeNames.name(mode);
        }
    }
}

TEST_F(RendererTest, PhongFacingHitIsDiffusePlusAmbientPlusSpecular) {
    auto grid = scanvdb::analysis::makeGaussianBlob(5.0, {12, 12, 12}, Coord(25));
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = cs.height = 33;
    const Camera camera(cs, scene.worldBounds());
    RenderSettings s;
    s.iso.iso = 0.5f;
    const Film film = renderImage(scene, camera, s);
    // The centre pixel sees the sphere head on: N = L = V, so every term is at its maximum.
    const float* c = film.rgba(16, 16);
    const PhongParams& ph = s.phong;
    EXPECT_NEAR(c[0], ph.diffuse.x() * (1 + ph.ambient) + ph.specular.x(), 0.02);
    EXPECT_NEAR(c[2], ph.diffuse.z() * (1 + ph.ambient) + ph.specular.z(), 0.02);
}

TEST_F(RendererTest, IsoOutsideTheValueRangeRendersEmpty) {
    auto grid = scanvdb::analysis::makeGaussianBlob(4.0, {8, 8, 8}, Coord(17));
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = cs.height = 16;
    const Camera camera(cs, scene.worldBounds());
    RenderSettings s;
    s.iso.iso = 2.0f;
    s.background = {0.1f, 0.2f, 0.3f, 1.f};
    RenderStats stats;
    const Film film = renderImage(scene, camera, s, &stats);
    EXPECT_EQ(film.hitCount(), 0u);
    EXPECT_EQ(stats.hits, 0u);
    EXPECT_FLOAT_EQ(film.rgba(5, 5)[2], 0.3f);
}

TEST_F(RendererTest, ARenderBuildsOnlyTheSuperBlocksItsRaysReach) {
    // Two blobs 600 voxels apart on every axis, each in its own super-blocks: a view framed on
    // the first builds its coefficients and tables and none of the second's, and a view of
    // the second then builds those. (The second blob lies 600 voxels off every ray of the
    // first view, whatever its direction.)
    const VolumeScene scene(scanvdb::test::blobAndCopy(600)); // 600 = 75 leaves
    const BSplineCoefficients& coefficients = scene.bsplineCoefficients();
    auto boxOf = [](double c) {
        return openvdb::BBoxd(openvdb::Vec3d(c - 12.5), openvdb::Vec3d(c + 12.5));
    };
    CameraSettings cs;
    cs.width = cs.height = 48;
    RenderSettings s;
    s.aovs = false;
    const size_t before = scene.tableBytes();
    RenderStats first;
    renderImage(scene, Camera(cs, boxOf(12)), s, &first);
    const size_t nearBuilt = coefficients.builtSuperBlocks();
    const size_t nearTables = scene.tableBytes();
    EXPECT_GT(first.hits, 100u); // the blob's disc
    EXPECT_GT(nearBuilt, 0u);
    EXPECT_LT(nearBuilt, coefficients.superBlocks());
    EXPECT_GT(nearTables, before);
    RenderStats second;
    renderImage(scene, Camera(cs, boxOf(612)), s, &second);
    // The same blob, translated by whole leaves: about the same hits (the sample positions
    // differ by rounding only).
    EXPECT_NEAR(double(second.hits), double(first.hits), 0.02 * double(first.hits));
    EXPECT_GT(coefficients.builtSuperBlocks(), nearBuilt);
    EXPECT_GT(scene.tableBytes(), nearTables);
}
