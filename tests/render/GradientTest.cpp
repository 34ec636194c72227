/// @file GradientTest.cpp
/// @brief Normals against the known radial normal of a Gaussian blob's iso-sphere, for every
/// gradient operator, on isotropic and anisotropic voxels; the course project's hand-written
/// differences against OpenVDB's CD_2ND.

#include "scanvdb/render/Gradient.h"
#include "scanvdb/core/Error.h"
#include "scanvdb/render/BSplineCoefficients.h"
#include <scanvdb/analysis/AnalyticScene.h>

#include <openvdb/math/Operators.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

class GradientTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

double angleDeg(const Vec3d& a, const Vec3d& b) {
    return std::atan2(a.cross(b).length(), a.dot(b)) * 180.0 / M_PI;
}

/// Max angle (degrees) between the sampler's normal and the outward radial direction at 500
/// random points of the iso-0.5 sphere.
double maxRadialAngle(const VolumeScene& scene, const GradientSettings& gs,
                      const Vec3d& centreWorld, double radius, int* failures = nullptr) {
    GradientSampler sampler(scene, gs);
    std::mt19937 rng(11);
    std::normal_distribution<double> gauss;
    double worst = 0;
    for (int n = 0; n < 500; ++n) {
        const Vec3d u = Vec3d(gauss(rng), gauss(rng), gauss(rng)).unitSafe();
        const Vec3d w = centreWorld + radius * u;
        auto nrm = sampler.normal(scene.grid().transform().worldToIndex(w));
        if (!nrm) {
            if (failures)
                ++*failures;
            continue;
        }
        EXPECT_NEAR(nrm->length(), 1.0, 1e-9);
        worst = std::max(worst, angleDeg(*nrm, u));
    }
    return worst;
}

} // namespace

TEST_F(GradientTest, HandFDEqualsOpenVDBCentralDifferencesAtGridPoints) {
    auto grid = scanvdb::analysis::makeGaussianBlob(5, Vec3d(10.3, 9.8, 10.1), Coord(21));
    VolumeScene scene(grid);
    GradientSettings gs;
    gs.kind = GradientKind::HandFD;
    GradientSampler hand(scene, gs);
    auto acc = grid->getConstAccessor();
    double worst = 0;
    for (int i = 1; i < 20; ++i)
        for (int j = 1; j < 20; j += 2)
            for (int k = 1; k < 20; k += 3) {
                const Coord ijk(i, j, k);
                const Vec3d cd2 =
                    openvdb::math::ISGradient<openvdb::math::CD_2ND>::result(acc, ijk);
                const Vec3d h = hand.gridPointGradient(ijk);
                worst = std::max(worst, (h - cd2.unitSafe()).length());
            }
    EXPECT_LT(worst, 1e-6);
}

TEST_F(GradientTest, NormalsAreRadialOnIsotropicVoxels) {
    const double sigma = 12;
    const Vec3d c(32.3, 31.7, 32.1);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(64));
    VolumeScene scene(grid);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f);
    struct Case {
        GradientKind kind;
        FilterKind filter;
        bool q8;
        double maxDeg;
    };
    // Bounds: about twice the measured worst angle (printed below).
    const Case cases[] = {
        {GradientKind::CD2, FilterKind::CatmullRom, false, 0.05},
        {GradientKind::CD2, FilterKind::Linear, false, 0.12},
        {GradientKind::CD4, FilterKind::CatmullRom, false, 0.005},
        {GradientKind::CD6, FilterKind::CatmullRom, false, 0.005},
        {GradientKind::Analytic, FilterKind::Linear, false, 5},
        {GradientKind::Analytic, FilterKind::CatmullRom, false, 0.25},
        {GradientKind::Analytic, FilterKind::BSpline, false, 0.003},
        {GradientKind::Precomputed, FilterKind::CatmullRom, false, 0.05},
        {GradientKind::HandFD, FilterKind::CatmullRom, false, 0.05},
        {GradientKind::HandFD, FilterKind::CatmullRom, true, 1.4},
    };
    double cd2Linear = 0, analyticLinear = 0;
    for (const Case& k : cases) {
        GradientSettings gs{k.kind, k.filter, k.q8};
        int failures = 0;
        const double deg = maxRadialAngle(scene, gs, c, R, &failures);
        std::printf("%-9s %-10s %s max angle %.3g deg\n", kGradientNames.name(k.kind),
                    kFilterNames.name(k.filter), k.q8 ? "8-bit" : "     ", deg);
        EXPECT_EQ(failures, 0);
        EXPECT_LT(deg, k.maxDeg) << kGradientNames.name(k.kind) << " "
                                 << kFilterNames.name(k.filter);
        if (k.kind == GradientKind::CD2 && k.filter == FilterKind::Linear)
            cd2Linear = deg;
        if (k.kind == GradientKind::Analytic && k.filter == FilterKind::Linear)
            analyticLinear = deg;
    }
    // The trilinear analytic gradient is far worse than interpolated differences (measured in
    // docs/BENCHMARKS.md, the normals study).
    EXPECT_GT(analyticLinear, 5 * cd2Linear);
}

TEST_F(GradientTest, AnisotropicVoxelsGoThroughTheJacobianExceptHandFD) {
    const Vec3d voxel(1, 1, 2.5), origin(-300, 20, 1e5);
    const double sigma = 12;
    const Vec3d ci(32.2, 31.6, 12.9);
    auto grid = scanvdb::analysis::makeGaussianBlob(sigma, ci, Coord(64, 64, 26), voxel, origin);
    VolumeScene scene(grid);
    const Vec3d c = scanvdb::analysis::gaussianBlobCentre(ci, voxel, origin);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f, voxel);
    for (auto kind : {GradientKind::CD2, GradientKind::CD4, GradientKind::CD6,
                      GradientKind::Analytic, GradientKind::Precomputed}) {
        const double deg =
            maxRadialAngle(scene, GradientSettings{kind, FilterKind::CatmullRom, false}, c, R);
        std::printf("anisotropic %-9s max angle %.3g deg\n", kGradientNames.name(kind), deg);
        // Measured: cd2 0.45, cd4 0.037, cd6 0.023, analytic 0.51, grid 0.45 degrees.
        EXPECT_LT(deg, kind == GradientKind::CD4 || kind == GradientKind::CD6 ? 0.08 : 1.0)
            << kGradientNames.name(kind);
    }
    // The hand-written differences ignore the 2.5x spacing: normals tilt by tens of degrees.
    const double hand = maxRadialAngle(
        scene, GradientSettings{GradientKind::HandFD, FilterKind::CatmullRom, false}, c, R);
    std::printf("anisotropic handfd    max angle %.3g deg (spacing ignored by design)\n", hand);
    EXPECT_GT(hand, 20.0);
}

TEST_F(GradientTest, ZeroGradientOrNonFinitePointGivesNoNormal) {
    auto flat = openvdb::FloatGrid::create(0.f);
    flat->fill(openvdb::CoordBBox(Coord(0), Coord(15)), 0.7f, true);
    VolumeScene scene(flat);
    for (auto kind : {GradientKind::CD2, GradientKind::CD6, GradientKind::Analytic,
                      GradientKind::Precomputed, GradientKind::HandFD}) {
        GradientSampler s(scene, GradientSettings{kind, FilterKind::CatmullRom, true});
        EXPECT_FALSE(s.normal(Vec3d(7.3, 8.1, 6.6))) << kGradientNames.name(kind);
        EXPECT_FALSE(s.normal(Vec3d(std::numeric_limits<double>::quiet_NaN(), 1, 1)));
    }
}

TEST_F(GradientTest, AutoFollowsTheNoiseOfTheData) {
    // Auto is the B-spline gradient where the data is clean for the gradient it has, and
    // CD2-linear where noise is a large part of it: on the clean blob it must equal the
    // B-spline gradient at every point, and on the same blob plus noise (deviation 0.005, a
    // tenth of the gradient at the iso-sphere) CD2-linear; with noise 100x weaker it keeps the
    // B-spline gradient (the noise then costs it ~0.1 degree while CD2-linear's own error on
    // this sphere is ~0.02-0.06).
    const double sigma = 12;
    const Vec3d c(32.3, 31.7, 32.1);
    const double R = scanvdb::analysis::gaussianBlobRadius(sigma, 0.5f);
    for (double noise : {0.0, 0.00005, 0.005}) {
        auto grid = scanvdb::analysis::makeGaussianBlob(sigma, c, Coord(64));
        std::mt19937 rng(3);
        std::normal_distribution<double> gauss(0.0, noise > 0 ? noise : 1.0);
        if (noise > 0)
            for (auto it = grid->beginValueOn(); it; ++it)
                it.setValue(float(*it + gauss(rng)));
        VolumeScene scene(grid);
        const GradientKind want = noise > 0.001 ? GradientKind::CD2 : GradientKind::Analytic;
        const GradientSettings wantSettings{want, want == GradientKind::CD2 ? FilterKind::Linear
                                                                            : FilterKind::BSpline};
        GradientSampler autoSampler(scene, GradientSettings{}), wanted(scene, wantSettings);
        EXPECT_EQ(GradientSettings{}.kind, GradientKind::Auto) << "the default";
        std::mt19937 pick(17);
        std::normal_distribution<double> dir;
        int same = 0;
        for (int n = 0; n < 400; ++n) {
            const Vec3d u = Vec3d(dir(pick), dir(pick), dir(pick)).unitSafe();
            const Vec3d p = scene.grid().transform().worldToIndex(c + R * u);
            same += autoSampler.autoChoice(p) == want;
            const auto a = autoSampler.normal(p), b = wanted.normal(p);
            ASSERT_TRUE(a && b);
            if (autoSampler.autoChoice(p) == want) {
                EXPECT_EQ(*a, *b);
            }
        }
        EXPECT_GE(same, noise == 0.005 ? 380 : 400) << "noise " << noise;
    }
}

TEST_F(GradientTest, AutoWithTheSmoothingFilterIsThatFiltersGradient) {
    // With the smoothing filter, auto is that filter's own analytic gradient: the same normal
    // as the filter's gradient taken through Filter.h and carried to world space by hand. On
    // the thin shell, whose prefiltered B-spline rings across its 1.2 voxels, that normal is
    // the better one at the true surface (the study: 3.2 against auto's 6.8 degrees).
    const scanvdb::analysis::AnalyticScene shell = scanvdb::analysis::makeThinShell();
    const VolumeScene scene(shell.grid);
    GradientSampler smooth(scene, GradientSettings{GradientKind::Auto, FilterKind::Smooth}),
        defaultAuto(scene, GradientSettings{});
    EXPECT_EQ(smooth.blockFilter(), FilterKind::Smooth);
    EXPECT_EQ(defaultAuto.blockFilter(), FilterKind::BSpline);
    const FloatAccessor acc = shell.grid->getConstAccessor();
    const auto& xform = shell.grid->transform();
    const std::vector<Vec3d> pts =
        scanvdb::analysis::surfacePoints(shell.truth, shell.interior, 600);
    ASSERT_GT(pts.size(), 500u);
    double sumSmooth = 0, sumDefault = 0;
    int count = 0;
    for (const Vec3d& w : pts) {
        const Vec3d p = xform.worldToIndex(w);
        const Vec3d g = xform.baseMap()->applyIJT(sampleGradient(FilterKind::Smooth, acc, p), p);
        const auto a = smooth.normal(p), b = defaultAuto.normal(p);
        ASSERT_TRUE(a && b && g.length() > 0);
        EXPECT_LT((*a + g / g.length()).length(), 1e-12) << p;
        const Vec3d truth = -shell.truth.gradient(w).unitSafe();
        sumSmooth += angleDeg(*a, truth);
        sumDefault += angleDeg(*b, truth);
        ++count;
    }
    EXPECT_LT(sumSmooth / count, 0.6 * (sumDefault / count))
        << "smooth " << sumSmooth / count << " auto " << sumDefault / count;
}

TEST_F(GradientTest, BlockShortcutsGiveTheSameNormalsAsTheLookups) {
    // CD2-linear reads one 4^3 block instead of 48 lookups, and the B-spline gradient may take
    // the coefficient block a root search left behind: both must give, to the last bit, what
    // the per-voxel form gives (OpenVDB's CD2 at the 8 corners, weighted trilinearly; the
    // B-spline gradient through the sampler's own load). Points cross leaf faces (8, 16),
    // negative coordinates and tiles, where the block is read piece by piece.
    auto grid = scanvdb::analysis::makeGaussianBlob(6, Vec3d(7.6, 8.2, -0.7), Coord(24));
    grid->tree().addTile(1, Coord(-40, -40, -40), 0.3f, true);
    VolumeScene scene(grid);
    GradientSettings lin{GradientKind::CD2, FilterKind::Linear};
    GradientSampler cd2(scene, lin), hand(scene, lin), bs(scene, GradientSettings{}),
        smooth(scene, GradientSettings{GradientKind::Auto, FilterKind::Smooth});
    const auto& xform = grid->transform();
    const CoefficientAccessor coeffs(scene.bsplineCoefficients());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-12.0, 20.0);
    int compared = 0;
    for (int n = 0; n < 3000; ++n) {
        const Vec3d p(u(rng), u(rng), u(rng));
        const Coord c(int(std::floor(p.x())), int(std::floor(p.y())), int(std::floor(p.z())));
        const Vec3d t = p - c.asVec3d();
        Vec3d g(0);
        for (int i = 0; i < 8; ++i) {
            const int ix = (i >> 2) & 1, iy = (i >> 1) & 1, iz = i & 1;
            const double w =
                (ix ? t.x() : 1 - t.x()) * (iy ? t.y() : 1 - t.y()) * (iz ? t.z() : 1 - t.z());
            if (w != 0.0)
                g += w * hand.gridPointGradient(c.offsetBy(ix, iy, iz));
        }
        // The sampler's own steps after the gradient: the flat-spot test, the inverse
        // transpose Jacobian, the division by the length.
        const double scale = double(scene.maxValue()) - double(scene.minValue());
        std::optional<Vec3d> want;
        if (g.length() > 1e-7 * scale) {
            const Vec3d gw = xform.baseMap()->applyIJT(g, p);
            want = -gw / gw.length();
        }
        const auto got = cd2.normal(p);
        ASSERT_EQ(bool(got), bool(want)) << p;
        if (got) {
            EXPECT_EQ(*got, *want) << p;
        }
        float block[64];
        loadBlock(coeffs, c.offsetBy(-1), 4, block);
        const auto reused = bs.normal(p, block), own = bs.normal(p);
        ASSERT_EQ(bool(reused), bool(own)) << p;
        if (own) {
            EXPECT_EQ(*reused, *own) << p;
            ++compared;
        }
        // The smoothing filter's gradient takes the voxels' block.
        loadBlock(grid->getConstAccessor(), c.offsetBy(-1), 4, block);
        const auto reusedSmooth = smooth.normal(p, block), ownSmooth = smooth.normal(p);
        ASSERT_EQ(bool(reusedSmooth), bool(ownSmooth)) << p;
        if (ownSmooth) {
            EXPECT_EQ(*reusedSmooth, *ownSmooth) << p;
        }
    }
    EXPECT_GT(compared, 1000);
}
