/// @file IsoIntersectorTest.cpp
/// @brief Iso-surface hits against independent truth: the known sphere of a Gaussian blob,
/// brute-force sampling of the trilinear interpolant, thin sheets, and the hard cases.

#include "scanvdb/render/IsoIntersector.h"
#include "scanvdb/core/Error.h"
#include "scanvdb/render/BSplineCoefficients.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;
using Ray = openvdb::math::Ray<double>;

namespace {

class IsoIntersectorTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

struct SphereStats {
    double maxErr = 0;
    int hits = 0, misses = 0, inside = 0;
    long samples = 0;
};

/// Parallel rays (direction @a dir) over a square of half-size 0.9 R around the sphere, and
/// rays from @a eye towards points near the centre; error = | |hit - centre| - R | in world.
SphereStats sphereStats(const VolumeScene& scene, const IsoSettings& s, const Vec3d& centre,
                        double radius, const Vec3d& dir, const Vec3d& eye) {
    SphereStats st;
    IsoIntersector isect(scene, s);
    Vec3d u = dir.cross(Vec3d(0.3, 0.5, 0.81)).unitSafe(), v = dir.cross(u).unitSafe();
    auto record = [&](const Ray& ray, bool expectHit) {
        int samples = 0;
        auto hit = isect.intersect(ray, &samples);
        st.samples += samples;
        if (!hit) {
            st.misses += expectHit;
            return;
        }
        ++st.hits;
        st.inside += hit->enteredInside;
        EXPECT_TRUE(std::isfinite(hit->t));
        st.maxErr = std::max(st.maxErr, std::abs((hit->world - centre).length() - radius));
        EXPECT_NEAR((ray(hit->t) - hit->world).length(), 0.0, 1e-6 * (1 + radius));
    };
    const int n = 24;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const double a = (2.0 * (i + 0.37) / n - 1) * 0.9 * radius;
            const double b = (2.0 * (j + 0.61) / n - 1) * 0.9 * radius;
            if (a * a + b * b > 0.81 * radius * radius)
                continue;
            const Vec3d o = centre + a * u + b * v - 3 * radius * dir;
            record(Ray(o, dir), true);
            const Vec3d target = centre + 0.6 * a * u + 0.6 * b * v;
            record(Ray(eye, (target - eye).unitSafe()), true);
        }
    }
    return st;
}

} // namespace

TEST_F(IsoIntersectorTest, HitsLieOnTheBlobSphereAtEachFilterFloor) {
    // sigma 12 voxels, iso 0.5: R = 12 sqrt(2 ln 2) = 14.13 voxels.
    const double sigma = 12;
    const Vec3d c(32.3, 31.7, 32.1);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(64));
    VolumeScene scene(grid);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f);
    const Vec3d dir = Vec3d(0.2, -0.3, 1).unitSafe(), eye(5, 70, -30);

    struct Case {
        const char* name;
        Refine refine;
        FilterKind refineFilter;
        March march;
        double lo, hi;
    };
    // [lo, hi]: the measured floor must be reached (< hi) and not beaten by far (> lo shows the
    // filter really is the one being used).
    const Case cases[] = {
        {"exact-linear", Refine::Exact, FilterKind::Linear, March::HddaRange, 2e-3, 0.02},
        {"exact-catmullrom", Refine::Exact, FilterKind::CatmullRom, March::HddaRange, 0, 1.5e-3},
        {"exact-bspline", Refine::Exact, FilterKind::BSpline, March::HddaRange, 0, 1.5e-3},
        {"exact-catmullrom-hdda", Refine::Exact, FilterKind::CatmullRom, March::Hdda, 0, 1.5e-3},
        {"exact-catmullrom-fixed", Refine::Exact, FilterKind::CatmullRom, March::Fixed, 0, 1.5e-3},
        {"bisect-catmullrom", Refine::Bisect, FilterKind::CatmullRom, March::HddaRange, 0, 2e-3},
        {"secant-linear", Refine::Secant, FilterKind::Linear, March::HddaRange, 2e-3, 0.03},
        {"none", Refine::None, FilterKind::Linear, March::HddaRange, 0.05, 0.6},
    };
    for (const Case& k : cases) {
        IsoSettings s;
        s.iso = 0.5f;
        s.refine = k.refine;
        s.refineFilter = k.refineFilter;
        s.march = k.march;
        const SphereStats st = sphereStats(scene, s, c, R, dir, eye);
        std::printf("%-24s max | |x-c| - R | = %.3g voxel, %d hits, %.1f samples/ray\n", k.name,
                    st.maxErr, st.hits, double(st.samples) / std::max(1, st.hits));
        EXPECT_EQ(st.misses, 0) << k.name;
        EXPECT_EQ(st.inside, 0) << k.name;
        EXPECT_LT(st.maxErr, k.hi) << k.name;
        EXPECT_GT(st.maxErr, k.lo) << k.name;
    }
}

TEST_F(IsoIntersectorTest, AnisotropicVoxelsAndFarOriginKeepTheWorldSphere) {
    // Voxels (1, 1, 2.5) world units, origin at 1e5: the sphere is round in WORLD space.
    const Vec3d voxel(1, 1, 2.5), origin(1e5, -1e5, 1e5);
    const double sigma = 12;
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, Vec3d(32.2, 31.6, 12.9),
                                                    Coord(64, 64, 26), voxel, origin);
    VolumeScene scene(grid);
    const Vec3d c = scanvdb::analysis::gaussianBlobCentre(Vec3d(32.2, 31.6, 12.9), voxel, origin);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f, voxel);
    for (auto refineFilter : {FilterKind::Linear, FilterKind::CatmullRom}) {
        IsoSettings s;
        s.refineFilter = refineFilter;
        const SphereStats st =
            sphereStats(scene, s, c, R, Vec3d(0.1, 0.7, 0.7).unitSafe(), c + Vec3d(-40, 50, -45));
        std::printf("anisotropic %-10s max error %.3g world (%d hits)\n",
                    kFilterNames.name(refineFilter), st.maxErr, st.hits);
        EXPECT_EQ(st.misses, 0);
        // The z spacing is 2.5, so the index-space floors scale by up to 2.5 (and the cubic's
        // error grows as h^4 along z).
        EXPECT_LT(st.maxErr, refineFilter == FilterKind::Linear ? 0.08 : 0.02);
    }
}

TEST_F(IsoIntersectorTest, ExactLinearFindsTheFirstRootAgainstBruteForce) {
    // Random values in a 6^3 grid: the trilinear interpolant crosses iso several times per
    // cell along many rays. Truth: dense brute-force sampling of sampleValue(Linear).
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> val(0.f, 1.f);
    auto grid = openvdb::FloatGrid::create(0.f);
    auto wacc = grid->getAccessor();
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k)
                wacc.setValueOn(Coord(i, j, k), val(rng));
    VolumeScene scene(grid);
    IsoSettings s;
    s.iso = 0.62f;
    s.refineFilter = FilterKind::Linear;
    s.step = 3.0; // coarse: the cell walk, not the step, must find the crossings
    IsoIntersector isect(scene, s);
    auto acc = grid->getConstAccessor();
    std::uniform_real_distribution<double> pos(0.5, 4.5), ang(-1, 1);
    int compared = 0;
    for (int n = 0; n < 300; ++n) {
        const Vec3d o(pos(rng), pos(rng), -0.5);
        const Vec3d d = Vec3d(ang(rng), ang(rng), 1.5).unitSafe();
        const Ray ray(o, d);
        auto hit = isect.intersect(ray);
        // Brute force from the box entry (z = -0.5 here, rays go up in z).
        const double h = 1e-4;
        double tb = -1;
        bool leftBox = false;
        for (double t = 0; t < 20; t += h) {
            const Vec3d p = o + t * d;
            if (p.x() < -0.5 || p.y() < -0.5 || p.x() > 5.5 || p.y() > 5.5 || p.z() > 5.5) {
                leftBox = true;
                break;
            }
            if (sampleValue(FilterKind::Linear, acc, p) >= s.iso) {
                tb = t;
                break;
            }
        }
        if (tb < 0) {
            if (hit) { // only a tangential touch narrower than h may be missed by brute force
                EXPECT_NEAR(sampleValue(FilterKind::Linear, acc, hit->index), s.iso, 1e-4);
            }
            EXPECT_TRUE(leftBox || hit);
            continue;
        }
        ASSERT_TRUE(hit) << "ray " << n;
        if (hit->enteredInside) {
            EXPECT_LT(tb, h);
            continue;
        }
        ++compared;
        EXPECT_LE(hit->t, tb + 1e-9) << "ray " << n;
        EXPECT_GT(hit->t, tb - h - 1e-6) << "ray " << n;
        EXPECT_NEAR(sampleValue(FilterKind::Linear, acc, hit->index), s.iso, 1e-5);
    }
    EXPECT_GT(compared, 100);
}

TEST_F(IsoIntersectorTest, ExactLinearFindsASheetThinnerThanTheStep) {
    // One voxel layer of 0.6 at z = 10 in zeros, iso 0.5: trilinear exceeds iso only for
    // |z - 10| < 1/6 voxel, a band of a third of a voxel, marched with step 2.
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j)
            for (int k = 0; k < 20; ++k)
                acc.setValueOn(Coord(i, j, k), k == 10 ? 0.6f : 0.f);
    VolumeScene scene(grid);
    IsoSettings exact;
    exact.step = 2.0;
    exact.refineFilter = FilterKind::Linear;
    IsoSettings sampled = exact;
    sampled.refine = Refine::Secant;
    IsoIntersector isectExact(scene, exact), isectSampled(scene, sampled);
    int sampledMisses = 0;
    for (int n = 0; n < 40; ++n) {
        const Vec3d o(3.3 + 0.2 * n, 7.1, -2.0 + 0.05 * n);
        const Vec3d d = Vec3d(0.3, 0.1 * (n % 5), 1).unitSafe();
        auto hit = isectExact.intersect(Ray(o, d));
        ASSERT_TRUE(hit) << n;
        EXPECT_NEAR(hit->index.z(), 10.0 - 1.0 / 6.0, 1e-6) << n;
        sampledMisses += !isectSampled.intersect(Ray(o, d));
    }
    std::printf("sheet: step-2 sampled march missed %d of 40 rays, the cell walk none\n",
                sampledMisses);
    EXPECT_GT(sampledMisses, 0);
}

TEST_F(IsoIntersectorTest, RangeSkippingSavesSamplesAndAgrees) {
    // A small blob in a large active box of low values: HddaRange skips most leaves.
    auto grid = scanvdb::analysis::makeGaussianBlob(4, Vec3d(60.2, 60.4, 60.1), Coord(120));
    VolumeScene scene(grid);
    IsoSettings range;
    IsoSettings hdda = range;
    hdda.march = March::Hdda;
    IsoIntersector a(scene, range), b(scene, hdda);
    long sa = 0, sb = 0;
    for (int n = 0; n < 100; ++n) {
        const Ray ray(Vec3d(55 + 0.1 * n, 58 + 0.03 * n, -10), Vec3d(0, 0, 1));
        int ca = 0, cb = 0;
        auto ha = a.intersect(ray, &ca);
        auto hb = b.intersect(ray, &cb);
        sa += ca;
        sb += cb;
        ASSERT_EQ(bool(ha), bool(hb)) << n;
        if (ha) {
            EXPECT_NEAR(ha->t, hb->t, 1e-5);
        }
    }
    std::printf("samples per ray: hddarange %.1f, hdda %.1f\n", sa / 100.0, sb / 100.0);
    // Measured: 30 vs 137 samples per ray.
    EXPECT_LT(sa * 3, sb);
}

TEST_F(IsoIntersectorTest, OpenSurfaceReachingTheBoundary) {
    // Marschner-Lobb at 41^3: iso 0.5 reaches the box; its bottom face is above iso.
    auto grid = scanvdb::analysis::makeMarschnerLobb(41).grid; // voxel 2/40 = 0.05
    VolumeScene scene(grid);
    // Hits lie on the surface of the filter they were refined onto (B-spline values are read
    // from its coefficients).
    for (FilterKind f : {FilterKind::CatmullRom, FilterKind::BSpline}) {
        IsoSettings s;
        s.refineFilter = f;
        IsoIntersector isect(scene, s);
        const FloatAccessor acc = grid->getConstAccessor();
        const CoefficientAccessor coeff(scene.bsplineCoefficients());
        auto value = [&](const Vec3d& p) {
            return f == FilterKind::BSpline ? sampleValue(coeff, p) : sampleValue(f, acc, p);
        };
        int down = 0, up = 0;
        for (int i = 0; i < 30; ++i) {
            for (int j = 0; j < 30; ++j) {
                const double x = -0.95 + 1.9 * i / 29, y = -0.95 + 1.9 * j / 29;
                auto hit = isect.intersect(Ray(Vec3d(x, y, 3), Vec3d(0, 0, -1)));
                ASSERT_TRUE(hit);
                EXPECT_FALSE(hit->enteredInside);
                EXPECT_NEAR(value(hit->index), 0.5, 1e-5);
                ++down;
                auto below = isect.intersect(Ray(Vec3d(x, y, -3), Vec3d(0, 0, 1)));
                // The box reaches half a voxel past the last voxel centres and reads background
                // (0) there, so the above-iso bottom face shows where that blend crosses iso:
                // between the face (z = -1.025) and the last centres (z = -1).
                ASSERT_TRUE(below);
                EXPECT_GE(below->world.z(), -1 - 0.5 * 2.0 / 40 - 1e-9);
                EXPECT_LE(below->world.z(), -1.0 + 1e-9);
                ++up;
            }
        }
        EXPECT_EQ(down, 900);
        EXPECT_EQ(up, 900);
    }
}

TEST_F(IsoIntersectorTest, HardCasesTerminateWithoutNaN) {
    std::vector<IsoSettings> all;
    for (auto m : {March::Fixed, March::Hdda, March::HddaRange})
        for (auto r : {Refine::None, Refine::Bisect, Refine::Secant, Refine::Exact})
            for (auto f : {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline,
                           FilterKind::Smooth}) {
                IsoSettings s;
                s.march = m;
                s.refine = r;
                s.refineFilter = f;
                all.push_back(s);
            }
    auto check = [&](const openvdb::FloatGrid::Ptr& g, float iso, const std::vector<Ray>& rays) {
        VolumeScene scene(g);
        int hits = 0;
        for (IsoSettings s : all) {
            s.iso = iso;
            IsoIntersector isect(scene, s);
            for (const Ray& r : rays) {
                auto hit = isect.intersect(r);
                if (!hit)
                    continue;
                ++hits;
                EXPECT_TRUE(std::isfinite(hit->t) && hit->world.isFinite() &&
                            hit->index.isFinite());
            }
        }
        return hits;
    };
    std::vector<Ray> axisRays;
    for (double off : {0.0, 0.5, 1.0, 3.5, 4.0, -0.5}) {
        axisRays.emplace_back(Vec3d(off, 3.5, -20), Vec3d(0, 0, 1));
        axisRays.emplace_back(Vec3d(3.5, off, 20), Vec3d(0, 0, -1));
        axisRays.emplace_back(Vec3d(-20, off, off), Vec3d(1, 0, 0));
        axisRays.emplace_back(Vec3d(off, 30, 4.0), Vec3d(0, -1, 0));
    }
    // Integer data equal to an integer iso, and a plateau exactly at iso.
    auto ints = openvdb::FloatGrid::create(0.f);
    {
        auto a = ints->getAccessor();
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k)
                    a.setValueOn(Coord(i, j, k), float((i + j + k) % 3));
    }
    EXPECT_GT(check(ints, 1.f, axisRays), 0);
    {
        // A ray along a row of integer values 0,1,2: the hit is exactly at the voxel == iso.
        VolumeScene scene(ints);
        IsoSettings s;
        s.iso = 1.f;
        s.refineFilter = FilterKind::Linear;
        IsoIntersector isect(scene, s);
        auto hit = isect.intersect(Ray(Vec3d(-5, 0, 0), Vec3d(1, 0, 0)));
        ASSERT_TRUE(hit);
        EXPECT_NEAR(hit->index.x(), 1.0, 1e-9);
    }
    auto plateau = openvdb::FloatGrid::create(0.f);
    plateau->fill(openvdb::CoordBBox(Coord(2), Coord(5)), 0.5f, true);
    EXPECT_GT(check(plateau, 0.5f, axisRays), 0);
    // Empty grid and a single voxel.
    EXPECT_EQ(check(openvdb::FloatGrid::create(0.f), 0.5f, axisRays), 0);
    auto single = openvdb::FloatGrid::create(0.f);
    single->tree().setValueOn(Coord(3, 3, 3), 1.f);
    std::vector<Ray> toSingle = axisRays;
    toSingle.emplace_back(Vec3d(3, 3, -1e30), Vec3d(0, 0, 1));
    toSingle.emplace_back(Vec3d(3, 3, 3), Vec3d(0, 0, 1)); // starts inside
    EXPECT_GT(check(single, 0.5f, toSingle), 0);
    // NaN and Inf voxels never reach the intersector: the scene refuses them
    // (HardCasesTest.NonFiniteVoxelsAreRefusedNamingTheVoxel).
    // Camera inside the surface: hit at its start, flagged.
    {
        auto blob = scanvdb::analysis::makeGaussianBlob(6, Vec3d(16), Coord(33));
        VolumeScene scene(blob);
        IsoIntersector isect(scene, IsoSettings{});
        const Ray inside(Vec3d(16.2, 15.9, 16.4), Vec3d(0.6, 0.8, 0));
        auto hit = isect.intersect(inside);
        ASSERT_TRUE(hit);
        EXPECT_TRUE(hit->enteredInside);
        EXPECT_EQ(hit->t, inside.t0()); // Ray's default t0 is a tiny epsilon, not 0
    }
    // Tiny and huge voxels far from the origin.
    for (double vs : {1e-3, 1e3}) {
        const Vec3d origin(1e5, 1e5, -1e5);
        auto blob =
            scanvdb::analysis::makeGaussianBlob(6, Vec3d(16.3), Coord(33), Vec3d(vs), origin);
        VolumeScene scene(blob);
        const Vec3d c = scanvdb::analysis::gaussianBlobCentre(Vec3d(16.3), Vec3d(vs), origin);
        const double R = scanvdb::analysis::gaussianBlobRadius(6, 0.5f, Vec3d(vs));
        IsoIntersector isect(scene, IsoSettings{});
        auto hit = isect.intersect(Ray(c - Vec3d(0, 0, 40 * vs), Vec3d(0, 0, 1)));
        ASSERT_TRUE(hit);
        EXPECT_NEAR((hit->world - c).length(), R, 2e-3 * vs);
        EXPECT_FALSE(isect.intersect(Ray(c + Vec3d(0, 0, 40 * vs), Vec3d(0, 0, 1))));
    }
    // Degenerate rays.
    {
        auto blob = scanvdb::analysis::makeGaussianBlob(6, Vec3d(16), Coord(33));
        VolumeScene scene(blob);
        IsoIntersector isect(scene, IsoSettings{});
        const double nan = std::numeric_limits<double>::quiet_NaN();
        EXPECT_FALSE(isect.intersect(Ray(Vec3d(nan, 0, 0), Vec3d(0, 0, 1))));
        EXPECT_FALSE(isect.intersect(Ray(Vec3d(16, 16, -5), Vec3d(0, 0, 0))));
        EXPECT_FALSE(isect.intersect(Ray(Vec3d(16, 16, -5), Vec3d(0, 0, -1))));
    }
}

TEST_F(IsoIntersectorTest, MarchCountsAreTheBlocksTheRayCrosses) {
    // The counts behind docs/BENCHMARKS.md's "where the time of a ray goes": a grid of 0.1 on
    // [0, 63]^3 with one voxel of 1 at (60, 60, 60), iso 0.5. An axis ray far from that voxel
    // crosses the box widened by half a voxel, -0.5 to 63.5: blocks -1 to 7 along its axis,
    // nine steps, none a candidate, so no sub-block and no sample at all (the entry's block
    // lies below iso too). A ray through the voxel hits, and its refinement's cubic samples are
    // counted apart from the march's, with at most one block load per cubic sample.
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->tree().fill(openvdb::CoordBBox(Coord(0), Coord(63)), 0.1f, true);
    grid->tree().setValueOn(Coord(60, 60, 60), 1.f);
    VolumeScene scene(grid);
    IsoSettings s;
    IsoIntersector isect(scene, s);
    for (const Ray& ray :
         {Ray(Vec3d(4.5, 4.5, -10), Vec3d(0, 0, 1)), Ray(Vec3d(80, 20.2, 30.7), Vec3d(-1, 0, 0))}) {
        const MarchCounts before = isect.counts();
        int samples = 0;
        EXPECT_FALSE(isect.intersect(ray, &samples));
        EXPECT_EQ(isect.counts().blockSteps - before.blockSteps, 9u);
        EXPECT_EQ(isect.counts().subBlockSteps, before.subBlockSteps);
        EXPECT_EQ(isect.counts().cubicSamples, before.cubicSamples);
        EXPECT_EQ(samples, 0);
    }
    const MarchCounts before = isect.counts();
    int samples = 0;
    const auto hit = isect.intersect(Ray(Vec3d(60.1, 60.2, -5), Vec3d(0, 0, 1)), &samples);
    ASSERT_TRUE(hit);
    const MarchCounts& after = isect.counts();
    EXPECT_GT(after.subBlockSteps, before.subBlockSteps);
    const auto cubic = after.cubicSamples - before.cubicSamples;
    EXPECT_GE(cubic, 2u) << "the bracket's two ends at least";
    EXPECT_LT(cubic, std::uint64_t(samples));
    EXPECT_GE(after.cubicLoads - before.cubicLoads, 1u);
    EXPECT_LE(after.cubicLoads - before.cubicLoads, cubic);
    // A copy starts from zero.
    EXPECT_EQ(IsoIntersector(isect).counts().blockSteps, 0u);
}

TEST_F(IsoIntersectorTest, EachMarchPositionIsSampledOnce) {
    // Stripes along x (0 at even x, 1 at odd x): every block and sub-block straddles iso 0.5,
    // but a ray along y through even-x voxel centres reads only zeros (the trilinear weight
    // of the odd neighbours is exactly 0 there), so it misses after sampling every march
    // position. Along an axis the positions fall on every sub-block face, which the spans on
    // both sides hold: each must still be sampled once.
    auto grid = openvdb::FloatGrid::create(0.f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 32; ++j)
            for (int k = 0; k < 16; ++k)
                acc.setValueOn(Coord(i, j, k), float(i % 2));
    const VolumeScene scene(grid);
    IsoSettings s;
    s.iso = 0.5f;
    s.refine = Refine::Exact;
    IsoIntersector isect(scene, s);
    int samples = 0;
    const Ray ray(Vec3d(4.0, -5.0, 6.0), Vec3d(0.0, 1.0, 0.0));
    EXPECT_FALSE(isect.intersect(ray, &samples));
    // The box runs from y = -0.5 to 31.5: positions u = 0, 0.5, ..., 32, that is 65.
    EXPECT_EQ(samples, 65);
    EXPECT_GT(isect.counts().subBlockSteps, 0u);
}

TEST_F(IsoIntersectorTest, TheRootIsExactWhereTheSlopeIsBelowTheValuesRounding) {
    // A ramp along x far from zero, shallower than a float step of its values: 1000 + (x - 20)
    // / 1024. A float near 1000 moves in steps of 2^-14, so a float sample of the ramp stays
    // equal to the iso-value over 1/16 voxel. Every voxel value is exact in float, and the
    // cubic filters reproduce a linear ramp exactly, so the surface is the plane where the
    // ramp in double equals the float iso-value: x = 20 + (iso - 1000) * 1024 = 20.125. The
    // root search must find it to its 1e-6 voxel, which it can only do on samples it keeps in
    // double (as a float they leave the root undefined over the 1/16 voxel).
    auto grid =
        openvdb::FloatGrid::create(1000.f); // the ramp's value at x = 20: no step at the box
    auto acc = grid->getAccessor();
    for (int i = 0; i < 48; ++i)
        for (int j = 0; j < 48; ++j)
            for (int k = 0; k < 48; ++k)
                acc.setValueOn(Coord(i, j, k), float(1000.0 + (i - 20) / 1024.0));
    const VolumeScene scene(grid);
    const float iso = 1000.0001f;
    const double root = 20.0 + (double(iso) - 1000.0) * 1024.0;
    ASSERT_EQ(root, 20.125);
    for (const FilterKind filter : {FilterKind::BSpline, FilterKind::CatmullRom}) {
        SCOPED_TRACE(kFilterNames.name(filter));
        IsoSettings s;
        s.iso = iso;
        s.refineFilter = filter;
        IsoIntersector isect(scene, s);
        double worst = 0.0;
        int hits = 0;
        for (int r = 0; r < 40; ++r) {
            // Axis rays and oblique ones, over the box's middle (the ramp's prefilter is exact
            // there: the box's faces are 20 voxels away or the values meet the background).
            const Vec3d dir = Vec3d(1.0, 0.02 * (r % 7) - 0.06, 0.015 * (r % 5) - 0.03).unitSafe();
            const Ray ray(Vec3d(-3.0, 16.0 + 0.37 * r, 30.0 - 0.29 * r), dir);
            const auto hit = isect.intersect(ray);
            if (!hit)
                continue;
            ++hits;
            worst = std::max(worst, std::abs(hit->index.x() - root));
        }
        EXPECT_EQ(hits, 40);
        EXPECT_LT(worst, 1.5e-6) << "the root is off by " << worst << " voxel";
    }
}
