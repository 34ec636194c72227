/// @file MarchBruteForceTest.cpp
/// @brief Every march that skips space (Hdda, HddaRange) and the fixed march against a brute
/// force on the same rays: a march of 0.01 voxel over the whole box that samples the filter
/// itself and bisects its first crossing. Skipping may change the speed, never the hit.
///
/// Where the brute force finds no crossing, the march must miss. Where the trilinear field
/// (what the marches sample to detect) stays at/above iso for longer than a march step after
/// its first crossing, no march can step over it, and the hit must be the brute force's first
/// crossing of the refine filter. Rays that only graze the surface (shorter runs) are not
/// judged; the test requires most rays to be judged.

#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/IsoIntersector.h>

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

using WorldRay = IsoIntersector::Ray;

class MarchBruteForceTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// Four Gaussian blobs (sigma 3 to 4 voxels, peak 1) far apart in a 64^3 box, stored
/// sparsely (voxels below 1e-3 stay background 0), so that the marches have empty leaves
/// to skip. Voxels of 0.5 world units, offset: world and index differ.
openvdb::FloatGrid::Ptr sparseBlobs() {
    struct Blob {
        Vec3d c;
        double sigma;
    };
    const Blob blobs[] = {{Vec3d(12.3, 14.1, 10.7), 3.0},
                          {Vec3d(40.2, 20.6, 30.1), 4.0},
                          {Vec3d(25.5, 45.2, 50.4), 3.5},
                          {Vec3d(50.1, 50.3, 12.8), 3.0}};
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.5));
    grid->transform().postTranslate(Vec3d(3.0, -2.0, 1.0));
    auto acc = grid->getAccessor();
    for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 64; ++j)
            for (int k = 0; k < 64; ++k) {
                double v = 0;
                for (const Blob& b : blobs)
                    v += std::exp(-(Vec3d(i, j, k) - b.c).lengthSqr() / (2 * b.sigma * b.sigma));
                if (v > 1e-3)
                    acc.setValueOn(Coord(i, j, k), float(v));
            }
    return grid;
}

/// What the brute force finds on one ray.
struct BruteForce {
    std::optional<double> refineHit; ///< first crossing of the refine filter (world t)
    std::optional<double> linearHit; ///< first crossing of the trilinear field
    double linearRun = 0;            ///< index length it then stays at/above iso
};

/// Marches @a ray over the whole box of @a scene every @a h voxels with the trilinear field
/// and with @a filter, and bisects the first crossing of the latter to 1e-12 voxel.
BruteForce bruteForce(const VolumeScene& scene, FilterKind filter, float iso, const WorldRay& ray,
                      double h) {
    BruteForce out;
    WorldRay r = ray;
    if (!r.clip(scene.worldBounds()))
        return out;
    const auto& xform = scene.grid().transform();
    const FloatAccessor acc = scene.grid().getConstAccessor();
    const CoefficientAccessor coeff(scene.bsplineCoefficients());
    auto value = [&](FilterKind k, double t) {
        const Vec3d p = xform.worldToIndex(r(t));
        return double(k == FilterKind::BSpline ? sampleValue(coeff, p) : sampleValue(k, acc, p));
    };
    const double dt = h * xform.voxelSize().x(); // world step of h voxels (uniform voxels)
    const int n = int(std::ceil((r.t1() - r.t0()) / dt));
    for (int i = 0; i <= n; ++i) {
        const double t = std::min(r.t0() + i * dt, r.t1());
        if (!out.refineHit && value(filter, t) >= iso) {
            double a = std::max(r.t0(), t - dt), b = t;
            if (i == 0)
                a = b; // entered inside: the entry is the hit
            while (b - a > 1e-12 * xform.voxelSize().x()) {
                const double m = 0.5 * (a + b);
                (value(filter, m) >= iso ? b : a) = m;
            }
            out.refineHit = b;
        }
        const bool above = value(FilterKind::Linear, t) >= iso;
        if (!out.linearHit && above)
            out.linearHit = t;
        if (out.linearHit && out.linearRun == 0 && !above)
            out.linearRun = (t - *out.linearHit) / xform.voxelSize().x();
        if (out.refineHit && out.linearHit && out.linearRun > 0)
            break;
    }
    if (out.linearHit && out.linearRun == 0)
        out.linearRun = (r.t1() - *out.linearHit) / xform.voxelSize().x();
    return out;
}

/// Rays from a sphere around @a scene's box: half towards points near a blob (within 6 voxels
/// of its centre per axis), half towards points anywhere in the blobs' region, and the six
/// axis-aligned rays through the first blob's centre (the DDA's degenerate case).
std::vector<WorldRay> blobRays(const VolumeScene& scene) {
    const openvdb::BBoxd box = scene.worldBounds();
    const Vec3d centre = box.getCenter();
    const double radius = 0.5 * box.extents().length();
    const auto& xform = scene.grid().transform();
    const Vec3d centres[] = {Vec3d(12.3, 14.1, 10.7), Vec3d(40.2, 20.6, 30.1),
                             Vec3d(25.5, 45.2, 50.4), Vec3d(50.1, 50.3, 12.8)};
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<WorldRay> rays;
    while (rays.size() < 400) {
        Vec3d dir(u(rng), u(rng), u(rng));
        if (dir.length() < 0.1 || dir.length() > 1.0)
            continue;
        dir.normalize();
        const Vec3d eye = centre - 1.5 * radius * dir;
        const Vec3d near = centres[rays.size() / 2 % 4] + 6.0 * Vec3d(u(rng), u(rng), u(rng));
        const Vec3d target = rays.size() % 2
                                 ? centre + 0.4 * box.extents() * Vec3d(u(rng), u(rng), u(rng))
                                 : xform.indexToWorld(near);
        rays.emplace_back(eye, (target - eye).unitSafe());
    }
    const Vec3d c0 = xform.indexToWorld(centres[0]);
    for (int a = 0; a < 3; ++a)
        for (double s : {-1.0, 1.0}) {
            Vec3d dir(0.0);
            dir[a] = s;
            rays.emplace_back(c0 - 2.0 * radius * dir, dir);
        }
    return rays;
}

} // namespace

TEST_F(MarchBruteForceTest, SkippingMarchesFindTheBruteForceFirstHit) {
    const VolumeScene scene(sparseBlobs());
    const std::vector<WorldRay> rays = blobRays(scene);
    const float iso = 0.5f;
    const double step = 0.5; // voxels, the marches' step (Fixed: box length / 256, shorter)
    for (auto filter :
         {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline, FilterKind::Smooth}) {
        std::vector<BruteForce> truth;
        for (const WorldRay& r : rays)
            truth.push_back(bruteForce(scene, filter, iso, r, 0.02));
        for (auto march : {March::Fixed, March::Hdda, March::HddaRange}) {
            SCOPED_TRACE(std::string(kMarchNames.name(march)) + "/" + kFilterNames.name(filter));
            IsoSettings s;
            s.iso = iso;
            s.step = step;
            s.march = march;
            s.refine = Refine::Exact;
            s.refineFilter = filter;
            IsoIntersector isect(scene, s);
            int judgedHits = 0, judgedMisses = 0;
            for (std::size_t k = 0; k < rays.size(); ++k) {
                const BruteForce& bf = truth[k];
                const auto hit = isect.intersect(rays[k]);
                if (!bf.linearHit && !bf.refineHit) {
                    EXPECT_FALSE(hit) << "ray " << k << ": hit at t " << hit->t;
                    ++judgedMisses;
                    continue;
                }
                if (!bf.linearHit || !bf.refineHit || bf.linearRun <= step + 0.04)
                    continue; // grazing: a march of any step may step over it
                ASSERT_TRUE(hit) << "ray " << k << ": missed the brute force's hit at t "
                                 << *bf.refineHit;
                // Exact refinement stops within 1e-6 voxel; 0.5 world units per voxel.
                EXPECT_NEAR(hit->t, *bf.refineHit, 1e-5) << "ray " << k;
                ++judgedHits;
            }
            // About a quarter of the rays cross a blob and are judged, more pass between
            // them, few graze; the counts only keep the test from passing vacuously (about a
            // hundred judged hits, a few either side by compiler).
            EXPECT_GT(judgedHits, 80);
            EXPECT_GT(judgedMisses, 100);
            EXPECT_GT(judgedHits + judgedMisses, int(rays.size()) * 9 / 10);
        }
    }
}

TEST_F(MarchBruteForceTest, TheLeafPathFindsWhatTheBrickPathFinds) {
    // A grid whose march bricks would exceed the budget is marched from its leaves instead (a
    // Visible-Human-size volume): the same samples, so the same hits to the last bit.
    const openvdb::FloatGrid::Ptr grid = sparseBlobs();
    const VolumeScene withBricks(grid), fromLeaves(grid, SceneOptions{{}, std::size_t(0), {}});
    const std::vector<WorldRay> rays = blobRays(withBricks);
    int bricks = 0;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        bricks += withBricks.marchBrick(leaf->origin()) != nullptr;
        EXPECT_EQ(fromLeaves.marchBrick(leaf->origin()), nullptr);
    }
    EXPECT_GT(bricks, 10);
    for (auto filter :
         {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline, FilterKind::Smooth}) {
        SCOPED_TRACE(kFilterNames.name(filter));
        IsoSettings s;
        s.iso = 0.5f;
        s.refineFilter = filter;
        IsoIntersector a(withBricks, s), b(fromLeaves, s);
        int hits = 0;
        for (std::size_t k = 0; k < rays.size(); ++k) {
            int samplesA = 0, samplesB = 0;
            const auto ha = a.intersect(rays[k], &samplesA);
            const auto hb = b.intersect(rays[k], &samplesB);
            ASSERT_EQ(bool(ha), bool(hb)) << "ray " << k;
            EXPECT_EQ(samplesA, samplesB) << "ray " << k;
            if (ha) {
                EXPECT_EQ(ha->t, hb->t) << "ray " << k;
                ++hits;
            }
        }
        EXPECT_GT(hits, 80); // about a hundred: not a vacuous pass (see the test above)
    }
}
