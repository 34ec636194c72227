/// @file ExactHitsTest.cpp
/// @brief Hit positions that are known in closed form, through the public intersector and the
/// whole renderer: a single voxel and a one-voxel sheet seen along the axes, and axis rays
/// onto a sampled plane and a sampled sphere.
///
/// The truth is worked out here from the filters' definitions, not from the renderer's code:
/// the trilinear interpolant of an impulse is the tent 1 - |d| per axis; the Catmull-Rom
/// interpolant of an impulse is its kernel w(d) = 1.5|d|^3 - 2.5|d|^2 + 1 (|d| < 1) per axis,
/// and Catmull-Rom reproduces every quadratic (so a sampled plane or sphere is exact);
/// trilinear reproduces every linear function, and along a line through voxel centres it is
/// the linear interpolation of the samples on that line.

#include "support/TestGrids.h"
#include <scanvdb/render/IsoIntersector.h>
#include <scanvdb/render/Renderer.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <string>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class ExactHitsTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// The Catmull-Rom kernel on |d| < 1 (the only lobe above zero).
double catmullRom(double d) {
    d = std::abs(d);
    return d < 1.0 ? (1.5 * d - 2.5) * d * d + 1.0 : 0.0;
}

/// The d in [0, 1] where the decreasing function @a f crosses @a level (bisection to 1e-15).
double crossing(const std::function<double(double)>& f, double level) {
    double lo = 0.0, hi = 1.0; // f(lo) >= level > f(hi)
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) >= level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

/// Every march, with exact refinement onto @a filter.
std::vector<IsoSettings> exactSettings(float iso, FilterKind filter) {
    std::vector<IsoSettings> out;
    for (auto m : {March::Fixed, March::Hdda, March::HddaRange}) {
        IsoSettings s;
        s.iso = iso;
        s.march = m;
        s.refine = Refine::Exact;
        s.refineFilter = filter;
        out.push_back(s);
    }
    return out;
}

std::string nameOf(const IsoSettings& s) {
    return std::string(kMarchNames.name(s.march)) + "/" + kFilterNames.name(s.refineFilter);
}

/// The six axis directions.
const Vec3d kAxes[6] = {Vec3d(1, 0, 0),  Vec3d(-1, 0, 0), Vec3d(0, 1, 0),
                        Vec3d(0, -1, 0), Vec3d(0, 0, 1),  Vec3d(0, 0, -1)};

/// Intersects the ray from @a eye along @a dir and expects a hit at world point @a expect,
/// not on a face of the box (the march entered below iso), within @a tol.
void expectHitAt(IsoIntersector& isect, const Vec3d& eye, const Vec3d& dir, const Vec3d& expect,
                 double tol) {
    const auto hit = isect.intersect(IsoIntersector::Ray(eye, dir));
    ASSERT_TRUE(hit) << "no hit from " << eye << " along " << dir;
    EXPECT_FALSE(hit->enteredInside);
    EXPECT_NEAR((hit->world - expect).length(), 0.0, tol)
        << "hit " << hit->world << " expected " << expect;
    EXPECT_NEAR(hit->t, (expect - eye).length(), tol);
}

} // namespace

TEST_F(ExactHitsTest, SingleVoxelAlongEachAxis) {
    // One voxel of value 1 at c in a zero background: the box is the voxel's cell, and the
    // surface at iso is where the per-axis product of the filter's impulse response reaches it.
    const Coord c(3, 3, 3);
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(c, 1.f);
    const VolumeScene scene(grid);
    const Vec3d centre(3.0);
    struct Filter {
        FilterKind kind;
        std::function<double(double)> kernel;
    };
    const Filter filters[] = {
        {FilterKind::Linear, [](double d) { return std::max(0.0, 1.0 - std::abs(d)); }},
        {FilterKind::CatmullRom, catmullRom}};
    // Rays through the centre (iso 0.75) and off it by (0.2, 0.1) across the ray (iso 0.6).
    for (const auto& [offA, offB, iso] : {std::tuple{0.0, 0.0, 0.75f}, {0.2, 0.1, 0.6f}}) {
        for (const Filter& f : filters) {
            const double across = f.kernel(offA) * f.kernel(offB);
            const double d = crossing(f.kernel, iso / across);
            for (const IsoSettings& s : exactSettings(iso, f.kind)) {
                SCOPED_TRACE(nameOf(s) + " offset " + std::to_string(offA));
                IsoIntersector isect(scene, s);
                for (const Vec3d& dir : kAxes) {
                    // Two axes across the ray: the offsets go on them in order.
                    const int axis = dir.x() ? 0 : dir.y() ? 1 : 2;
                    Vec3d off(0.0);
                    off[(axis + 1) % 3] = offA;
                    off[(axis + 2) % 3] = offB;
                    const Vec3d eye = centre + off - 10.0 * dir;
                    expectHitAt(isect, eye, dir, centre + off - d * dir, 1e-5);
                }
            }
        }
    }
}

TEST_F(ExactHitsTest, OneVoxelSheetAlongItsNormal) {
    // A sheet of 1s at y = 8 in zeros over 16^3: in the sheet's interior (2 voxels from its
    // edges) both filters are constant across it, so the hit is the 1D crossing along y.
    const VolumeScene scene(scanvdb::test::oneVoxelSheet(16, 8));
    const float iso = 0.5f;
    const double dLinear = 1.0 - iso, dCubic = crossing(catmullRom, iso);
    for (const auto& [kind, d] :
         {std::pair{FilterKind::Linear, dLinear}, std::pair{FilterKind::CatmullRom, dCubic}}) {
        for (const IsoSettings& s : exactSettings(iso, kind)) {
            SCOPED_TRACE(nameOf(s));
            IsoIntersector isect(scene, s);
            for (double x : {2.0, 5.25, 7.5, 13.0})
                for (double z : {2.0, 8.75, 13.0}) {
                    expectHitAt(isect, Vec3d(x, -20, z), Vec3d(0, 1, 0), Vec3d(x, 8 - d, z), 1e-5);
                    expectHitAt(isect, Vec3d(x, 40, z), Vec3d(0, -1, 0), Vec3d(x, 8 + d, z), 1e-5);
                }
        }
    }
}

TEST_F(ExactHitsTest, AxisRaysOntoASampledPlane) {
    // f = 0.5 + 0.25 (y - 5.3) over 16^3: every filter reproduces a linear function away from
    // the box's faces, so the hit of iso 0.5 is the plane y = 5.3 exactly. The prefiltered
    // B-spline also sees the step to the zero background at the faces; its influence decays
    // by a factor 0.268 per voxel, so it is held to 1e-3 voxel here, 6 voxels in.
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j)
            for (int k = 0; k < 16; ++k)
                acc.setValueOn(Coord(i, j, k), float(0.5 + 0.25 * (j - 5.3)));
    const VolumeScene scene(grid);
    for (auto kind :
         {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline, FilterKind::Smooth}) {
        // The smoothing B-spline reproduces a linear field exactly, as the interpolating
        // filters do.
        const double tol = kind == FilterKind::BSpline ? 1e-3 : 1e-5;
        for (const IsoSettings& s : exactSettings(0.5f, kind)) {
            SCOPED_TRACE(nameOf(s));
            IsoIntersector isect(scene, s);
            for (double x : {6.0, 7.3, 9.0})
                for (double z : {6.0, 8.5, 9.0})
                    expectHitAt(isect, Vec3d(x, -30, z), Vec3d(0, 1, 0), Vec3d(x, 5.3, z), tol);
        }
    }
}

TEST_F(ExactHitsTest, AxisRaysOntoASampledSphere) {
    // f = 1 - |p - c|^2 / 64 sampled over 24^3 (c = (11.3, 11.6, 11.8)); iso 0.5 is the
    // sphere of radius sqrt(32). Catmull-Rom reproduces the quadratic: the hit is on the true
    // sphere. Along a line through voxel centres trilinear is the linear interpolation of the
    // samples on the line: the hit is that polyline's crossing, found here cell by cell.
    const Vec3d c(11.3, 11.6, 11.8);
    auto field = [&](const Vec3d& p) { return 1.0 - (p - c).lengthSqr() / 64.0; };
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j)
            for (int k = 0; k < 24; ++k)
                acc.setValueOn(Coord(i, j, k), float(field(Vec3d(i, j, k))));
    const VolumeScene scene(grid);
    const double r2 = 32.0;
    for (double x : {10.0, 11.0, 13.0})
        for (double z : {11.0, 12.0, 14.0}) {
            SCOPED_TRACE("x " + std::to_string(x) + " z " + std::to_string(z));
            const double across = (x - c.x()) * (x - c.x()) + (z - c.z()) * (z - c.z());
            const double yTrue = c.y() - std::sqrt(r2 - across);
            // The polyline through the float samples (what the grid stores) at integer y.
            double yLinear = 0;
            for (int j = 0; j < 23; ++j) {
                const double a = double(float(field(Vec3d(x, j, z)))) - 0.5;
                const double b = double(float(field(Vec3d(x, j + 1, z)))) - 0.5;
                if (a < 0 && b >= 0) {
                    yLinear = j + a / (a - b);
                    break;
                }
            }
            ASSERT_GT(yLinear, 0.0);
            for (const IsoSettings& s : exactSettings(0.5f, FilterKind::CatmullRom)) {
                IsoIntersector isect(scene, s);
                // Float samples: ~6e-8 relative in the values, ~1e-6 voxel in the hit.
                expectHitAt(isect, Vec3d(x, -10, z), Vec3d(0, 1, 0), Vec3d(x, yTrue, z), 1e-4);
            }
            for (const IsoSettings& s : exactSettings(0.5f, FilterKind::Linear)) {
                IsoIntersector isect(scene, s);
                expectHitAt(isect, Vec3d(x, -10, z), Vec3d(0, 1, 0), Vec3d(x, yLinear, z), 1e-5);
            }
        }
}

TEST_F(ExactHitsTest, RenderedDepthAndPositionOfTheSingleVoxel) {
    // The whole renderer, orthographic along +y with one pixel per 0.1 world unit around the
    // voxel: a pixel hits exactly where the tent product 0.75 is reachable, |a|, |b| small
    // enough, and its depth and P are those of the trilinear crossing.
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().setValueOn(Coord(3, 3, 3), 1.f);
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = cs.height = 10;
    cs.frame = 1.0; // pixel centres at 2.55 .. 3.45 in x and z
    cs.lookAt = Vec3d(3.0);
    cs.eye = Vec3d(3.0, -7.0, 3.0);
    cs.up = Vec3d(0, 0, 1);
    const Camera cam(cs, scene.worldBounds());
    RenderSettings rs;
    rs.mode = Mode::Iso;
    rs.iso.iso = 0.6f;
    rs.iso.refine = Refine::Exact;
    rs.iso.refineFilter = FilterKind::Linear;
    const Film film = renderImage(scene, cam, rs);
    int hits = 0;
    for (int py = 0; py < 10; ++py)
        for (int px = 0; px < 10; ++px) {
            const Ray r = cam.pixelRay(px, py);
            const double a = r.eye().x() - 3.0, b = r.eye().z() - 3.0;
            const double across = (1 - std::abs(a)) * (1 - std::abs(b));
            // A peak exactly at iso would be a tangent hit: the pixel centres avoid it.
            ASSERT_GT(std::abs(across - 0.6), 1e-3);
            ASSERT_EQ(film.hit(px, py), across > 0.6) << px << "," << py;
            if (!film.hit(px, py))
                continue;
            ++hits;
            const double y = 3.0 - (1.0 - 0.6 / across);
            const PixelSample s = film.get(px, py);
            EXPECT_NEAR(double(s.z), y - r.eye().y(), 1e-5);
            EXPECT_NEAR(double(s.p[1]), y, 1e-5);
            EXPECT_NEAR(double(s.p[0]), r.eye().x(), 1e-5);
            EXPECT_NEAR(double(s.p[2]), r.eye().z(), 1e-5);
        }
    // 1-|a|, 1-|b| in {0.95, 0.85, 0.75, 0.65, 0.55}, each twice: 10 of the 25 pairs have a
    // product above 0.6 (4 with 0.95, 3 with 0.85, 2 with 0.75, 1 with 0.65), times 4 signs.
    EXPECT_EQ(hits, 40);
}
