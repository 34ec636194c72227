/// @file HardCasesTest.cpp
/// @brief Numerical hard cases through the whole renderer (renderImage): every pixel of every
/// plane (RGBA, Z, P, N) stays free of NaN, every render terminates (ctest's per-test timeout
/// turns a hang into a failure), and where the answer is known the picture matches it.
///
/// The intersector-level versions of several cases live in IsoIntersectorTest.cpp; these add
/// the shading, the normals and the tile loop on top, over every march, refinement and filter.

#include "scanvdb/render/Filter.h"
#include "scanvdb/render/Renderer.h"
#include "support/TestGrids.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class HardCasesTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// The settings every case runs: each march x refinement x filter, with each mode that
/// traces, and a gradient operator that varies with the combination (so all are exercised).
std::vector<RenderSettings> allSettings(float iso, double step = 0.5) {
    std::vector<RenderSettings> out;
    const GradientKind grads[] = {GradientKind::CD2,         GradientKind::CD4,
                                  GradientKind::CD6,         GradientKind::Analytic,
                                  GradientKind::Precomputed, GradientKind::HandFD};
    int n = 0;
    for (auto m : {March::Fixed, March::Hdda, March::HddaRange})
        for (auto r : {Refine::None, Refine::Bisect, Refine::Secant, Refine::Exact})
            for (auto f : {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline,
                           FilterKind::Smooth}) {
                RenderSettings s;
                s.mode = (n % 3 == 0) ? Mode::Iso : (n % 3 == 1) ? Mode::Normals : Mode::Phong;
                s.iso.iso = iso;
                s.iso.step = step;
                s.iso.march = m;
                s.iso.refine = r;
                s.iso.refineFilter = f;
                s.gradient.kind = grads[n % 6];
                s.gradient.filter = f;
                s.gradient.quantize8 = (n % 12) == 5;
                out.push_back(s);
                ++n;
            }
    return out;
}

/// No NaN anywhere; hits have finite Z and P and, in the shaded modes, a unit normal (the
/// viewer-facing fallback where the gradient vanished; iso mode stores none); misses keep
/// Z = +inf.
void expectClean(const Film& film, const std::string& what, Mode mode = Mode::Normals) {
    SCOPED_TRACE(what);
    int bad = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const PixelSample s = film.get(x, y);
            bool ok = true;
            for (float c : s.rgba)
                ok = ok && std::isfinite(c);
            for (float c : s.p)
                ok = ok && std::isfinite(c);
            for (float c : s.n)
                ok = ok && std::isfinite(c);
            ok = ok && !std::isnan(s.z) && !std::isnan(s.value);
            if (s.hit) {
                ok = ok && std::isfinite(s.z);
                const double nl = std::sqrt(double(s.n[0]) * s.n[0] + double(s.n[1]) * s.n[1] +
                                            double(s.n[2]) * s.n[2]);
                ok = ok && (mode == Mode::Iso ? nl == 0.0 : std::abs(nl - 1.0) < 1e-3);
            } else {
                ok = ok && std::isinf(s.z);
            }
            if (!ok && bad == 0) {
                ADD_FAILURE() << "pixel " << x << "," << y << " hit " << s.hit << " z " << s.z
                              << " p " << s.p[0] << "," << s.p[1] << "," << s.p[2] << " n "
                              << s.n[0] << "," << s.n[1] << "," << s.n[2] << " rgba " << s.rgba[0];
            }
            bad += !ok;
        }
    EXPECT_EQ(bad, 0);
}

/// Renders @a grid with every setting through @a camera; returns the hit count of each.
std::vector<std::size_t> renderAll(const openvdb::FloatGrid::Ptr& grid, const Camera& camera,
                                   const std::vector<RenderSettings>& settings,
                                   std::vector<RenderStats>* stats = nullptr) {
    const VolumeScene scene(grid);
    std::vector<std::size_t> hits;
    for (const RenderSettings& s : settings) {
        RenderStats st;
        const Film film = renderImage(scene, camera, s, &st);
        expectClean(film,
                    std::string(kMarchNames.name(s.iso.march)) + "/" +
                        kRefineNames.name(s.iso.refine) + "/" +
                        kFilterNames.name(s.iso.refineFilter) + "/" +
                        kGradientNames.name(s.gradient.kind),
                    s.mode);
        hits.push_back(film.hitCount());
        if (stats)
            stats->push_back(st);
    }
    return hits;
}

/// An orthographic camera looking along +y at @a lookAt, one world unit per pixel.
Camera orthoAlongY(const Vec3d& lookAt, int size, const openvdb::BBoxd& box) {
    CameraSettings cs;
    cs.width = cs.height = size;
    cs.frame = double(size);
    cs.lookAt = lookAt;
    cs.eye = lookAt - Vec3d(0, 50, 0);
    cs.up = Vec3d(0, 0, 1);
    return Camera(cs, box);
}

Camera orbit(const openvdb::BBoxd& box, int size, double az, double el, Projection p) {
    CameraSettings cs;
    cs.width = cs.height = size;
    cs.azimuthDeg = az;
    cs.elevationDeg = el;
    cs.projection = p;
    return Camera(cs, box);
}

const openvdb::BBoxd kBox(Vec3d(-0.5), Vec3d(8.5));

} // namespace

TEST_F(HardCasesTest, IntegerDataAtAnIntegerIsoAndAPlateauAtIso) {
    // (i+j+k) % 3 with iso 1: crossings land exactly on voxels (0/0 in a linear crossing).
    auto ints = openvdb::FloatGrid::create(0.f);
    auto a = ints->getAccessor();
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k)
                a.setValueOn(Coord(i, j, k), float((i + j + k) % 3));
    // Axis-parallel rays through voxel centres (integers) and through voxel faces (.5).
    for (double cx : {4.0, 4.5}) {
        const Camera cam = orthoAlongY(Vec3d(cx, 4, cx), 12, kBox);
        for (std::size_t h : renderAll(ints, cam, allSettings(1.f)))
            EXPECT_GT(h, 0u);
    }
    auto plateau = openvdb::FloatGrid::create(0.f);
    plateau->fill(openvdb::CoordBBox(Coord(2), Coord(5)), 0.5f, true);
    const Camera cam = orbit(kBox, 16, 30, 20, Projection::Perspective);
    for (std::size_t h : renderAll(plateau, cam, allSettings(0.5f)))
        EXPECT_GT(h, 0u);
}

TEST_F(HardCasesTest, ZeroGradientsFallBackWithoutNaN) {
    // A constant block above iso: every hit is on a cut-open face where all differences are 0.
    auto block = openvdb::FloatGrid::create(0.f);
    block->fill(openvdb::CoordBBox(Coord(0), Coord(7)), 1.f, true);
    std::vector<RenderStats> st;
    renderAll(block, orthoAlongY(Vec3d(3.5), 8, kBox), allSettings(0.5f), &st);
    for (const RenderStats& s : st)
        EXPECT_EQ(s.enteredInside, s.hits);
    // Eye at the exact centre of a symmetric blob (centre on a grid point): gradient 0 there.
    auto blob = scanvdb::analysis::makeGaussianBlob(4, Vec3d(8), Coord(17));
    CameraSettings cs;
    cs.projection = Projection::Perspective;
    cs.width = cs.height = 8;
    cs.eye = Vec3d(8);
    cs.lookAt = Vec3d(8, 9, 8);
    const VolumeScene scene(blob);
    const Camera cam(cs, scene.worldBounds());
    st.clear();
    renderAll(blob, cam, allSettings(0.5f), &st);
    for (const RenderStats& s : st) {
        EXPECT_EQ(s.hits, s.rays); // the camera is inside the surface: every ray starts there
        EXPECT_EQ(s.enteredInside, s.rays);
    }
}

TEST_F(HardCasesTest, EmptyAndSingleVoxelGridsTerminate) {
    const Camera persp = orbit(kBox, 16, 10, 10, Projection::Perspective);
    for (std::size_t h : renderAll(openvdb::FloatGrid::create(0.f), persp, allSettings(0.5f)))
        EXPECT_EQ(h, 0u);
    // A background above iso with no active voxel: still empty (nothing to march through).
    for (std::size_t h : renderAll(openvdb::FloatGrid::create(1.f), persp, allSettings(0.5f)))
        EXPECT_EQ(h, 0u);
    auto single = openvdb::FloatGrid::create(0.f);
    single->tree().setValueOn(Coord(3, 3, 3), 1.f);
    renderAll(single, orthoAlongY(Vec3d(3.0, 3.0, 3.0), 9, kBox), allSettings(0.5f));
    // Iso above every value: no hit, and the march must still end.
    for (std::size_t h : renderAll(single, persp, allSettings(2.f)))
        EXPECT_EQ(h, 0u);
}

TEST_F(HardCasesTest, NonFiniteVoxelsAreRefusedNamingTheVoxel) {
    // The renderer's one NaN policy: no non-finite value reaches a kernel, so the scene
    // refuses the grid and names the first bad voxel (leaf order) or the background.
    struct Case {
        Coord ijk;
        float value;
        const char* expect;
    };
    for (const Case& c :
         {Case{Coord(4, 4, 4), std::numeric_limits<float>::quiet_NaN(), "NaN"},
          Case{Coord(2, 4, 4), std::numeric_limits<float>::infinity(), "infinite"},
          Case{Coord(6, 4, 5), -std::numeric_limits<float>::infinity(), "infinite"}}) {
        auto bad = scanvdb::analysis::makeGaussianBlob(3, Vec3d(4), Coord(9));
        bad->getAccessor().setValueOn(c.ijk, c.value);
        try {
            VolumeScene scene(bad);
            ADD_FAILURE() << "accepted a grid holding " << c.expect;
        } catch (const scanvdb::Error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(c.expect), std::string::npos) << what;
            const std::string at = "(" + std::to_string(c.ijk.x()) + ", " +
                                   std::to_string(c.ijk.y()) + ", " + std::to_string(c.ijk.z()) +
                                   ")";
            EXPECT_NE(what.find(at), std::string::npos) << what;
        }
    }
    auto tile = openvdb::FloatGrid::create(0.f);
    tile->tree().addTile(1, Coord(0), std::numeric_limits<float>::quiet_NaN(), true);
    EXPECT_THROW(VolumeScene{tile}, scanvdb::Error);
    EXPECT_THROW(VolumeScene{openvdb::FloatGrid::create(std::numeric_limits<float>::infinity())},
                 scanvdb::Error);
}

TEST_F(HardCasesTest, GrazingRaysAtTheSilhouetteCoverTheDisc) {
    // Sphere of radius R seen orthographically: the hit pixels are the pixels whose centre
    // lies inside the disc, up to the pixels the silhouette crosses (grazing rays).
    const double sigma = 6, R = sigma * std::sqrt(2.0 * std::log(2.0));
    const Vec3d c(16.2, 15.9, 16.1);
    auto blob = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(33));
    const int n = 48;
    const openvdb::BBoxd box(Vec3d(-0.5), Vec3d(32.5));
    CameraSettings cs;
    cs.width = cs.height = n;
    cs.frame = 2.4 * R;
    cs.lookAt = c;
    cs.eye = c - Vec3d(0, 40, 0);
    cs.up = Vec3d(0, 0, 1);
    const Camera cam(cs, box);
    const double px = 2.4 * R / n;
    std::size_t inside = 0, border = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const Ray r = cam.pixelRay(i, j);
            const Vec3d oc = r.eye() - c;
            const double d = (oc - oc.dot(r.dir()) * r.dir()).length();
            inside += d < R - px;
            border += std::abs(d - R) <= px;
        }
    for (std::size_t h : renderAll(blob, cam, allSettings(0.5f))) {
        EXPECT_GE(h, inside);
        EXPECT_LE(h, inside + border);
    }
}

TEST_F(HardCasesTest, FarOffsetsAndExtremeVoxelSizesKeepTheSphere) {
    // Hit points rebuilt in double from the camera ray and the (float) depth lie on the world
    // sphere to a small fraction of a voxel. The P plane is float: at an offset of 1e5 it
    // resolves only ~0.008 world units, so it is checked only for being finite.
    for (double vs : {1e-3, 1.0, 1e3}) {
        for (double off : {0.0, 1e5}) {
            SCOPED_TRACE("voxel " + std::to_string(vs) + " offset " + std::to_string(off));
            const Vec3d origin(off, -off, off);
            auto blob =
                scanvdb::analysis::makeGaussianBlob(6, Vec3d(16.3), Coord(33), Vec3d(vs), origin);
            const VolumeScene scene(blob);
            const Vec3d c = scanvdb::analysis::gaussianBlobCentre(Vec3d(16.3), Vec3d(vs), origin);
            const double R = scanvdb::analysis::gaussianBlobRadius(6, 0.5f, Vec3d(vs));
            const Camera cam = orbit(scene.worldBounds(), 24, 35, 25, Projection::Perspective);
            RenderSettings s;
            s.mode = Mode::Normals;
            const Film film = renderImage(scene, cam, s);
            expectClean(film, "default");
            ASSERT_GT(film.hitCount(), 10u); // the sphere fills ~20 of the 576 pixels
            double worst = 0;
            for (int y = 0; y < 24; ++y)
                for (int x = 0; x < 24; ++x) {
                    if (!film.hit(x, y))
                        continue;
                    const Ray r = cam.pixelRay(x, y);
                    const Vec3d p = r(double(film.get(x, y).z));
                    worst = std::max(worst, std::abs((p - c).length() - R) / vs);
                }
            // Float depth: ~6e-8 relative of a distance of ~100 voxels, plus the cubic floor.
            EXPECT_LT(worst, 0.02);
        }
    }
}

TEST_F(HardCasesTest, ExactModeFindsASheetNarrowerThanTheStep) {
    // One voxel sheet of 1s at y = 8 in zeros, iso 0.9: the linear iso band is 0.2 voxel thick.
    const VolumeScene scene(scanvdb::test::oneVoxelSheet());
    // Oblique rays that all cross the sheet well inside its x/z extent.
    CameraSettings cs;
    cs.width = cs.height = 16;
    cs.frame = 6.0;
    cs.lookAt = Vec3d(7.5, 8.0, 7.5);
    cs.eye = cs.lookAt.value() - 30.0 * Vec3d(0.3, 1.0, 0.2).unitSafe();
    cs.up = Vec3d(0, 0, 1);
    const Camera cam(cs, scene.worldBounds());
    for (double step : {0.5, 1.0, 2.0}) {
        for (auto m : {March::Hdda, March::HddaRange}) {
            RenderSettings s;
            s.mode = Mode::Normals;
            s.iso.iso = 0.9f;
            s.iso.step = step;
            s.iso.march = m;
            s.iso.refine = Refine::Exact;
            s.iso.refineFilter = FilterKind::Linear;
            s.gradient.filter = FilterKind::Linear;
            const Film film = renderImage(scene, cam, s);
            expectClean(film, "sheet");
            EXPECT_EQ(film.hitCount(), film.pixelCount()) << "step " << step;
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 16; ++x) {
                    // The front face of the band: y = 8 - 0.1 (linear interpolant reaches 0.9).
                    const Vec3d p = cam.pixelRay(x, y)(double(film.get(x, y).z));
                    EXPECT_NEAR(p.y(), 7.9, 1e-4);
                }
        }
    }
}

TEST_F(HardCasesTest, ExactModeDepthIsTheFirstOfSeveralCrossingsInACell) {
    // Random data crosses the iso several times inside single cells; the exact linear render
    // must report the first crossing, found here by brute-force sampling of the trilinear
    // interpolant every 1e-4 voxel along each pixel ray.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    auto grid = scanvdb::analysis::sampleField([&](const Vec3d&) { return u(rng); }, Coord(6),
                                               scanvdb::analysis::scaleTranslate(Vec3d(1)));
    const VolumeScene scene(grid);
    const Camera cam = orbit(scene.worldBounds(), 20, 27, 31, Projection::Perspective);
    RenderSettings s;
    s.mode = Mode::Iso;
    s.iso.iso = 0.62f;
    s.iso.step = 2.0;
    s.iso.refine = Refine::Exact;
    s.iso.refineFilter = FilterKind::Linear;
    const Film film = renderImage(scene, cam, s);
    expectClean(film, "random", Mode::Iso);
    const auto acc = grid->getConstAccessor();
    const openvdb::BBoxd box = scene.worldBounds();
    int compared = 0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) {
            const Ray r = cam.pixelRay(x, y);
            Ray clipped = r;
            if (!clipped.clip(box))
                continue;
            std::optional<double> truth;
            for (double t = clipped.t0(); t <= clipped.t1(); t += 1e-4) {
                if (sampleValue(FilterKind::Linear, acc, r(t)) >= s.iso.iso) {
                    truth = t;
                    break;
                }
            }
            ASSERT_EQ(bool(truth), film.hit(x, y)) << x << "," << y;
            if (!truth)
                continue;
            if (*truth == clipped.t0())
                continue; // entered inside: counted apart
            EXPECT_NEAR(double(film.get(x, y).z), *truth, 2e-4) << x << "," << y;
            ++compared;
        }
    EXPECT_GT(compared, 50); // ~80 of the 400 rays cross the iso after entering below it
}
