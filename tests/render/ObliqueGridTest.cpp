/// @file ObliqueGridTest.cpp
/// @brief Slices and iso-surface AOVs on grids whose index-to-world map is rotated, rotated and
/// mirrored (a negative determinant), or sheared (a gantry tilt): a scan acquired at an angle.
///
/// - Slice: the picture is a world plane (Renderer.h, SliceSettings). Its raster is recomputed
///   here from the documented rule (square cells of the smallest voxel edge over the world box
///   of the active cells), and every pixel is checked against it: hit exactly where its world
///   point lies inside the active voxel centres' box, P that world point (on the plane), and
///   the value the analytic field there within the trilinear interpolation bound
///   (1/8) sum_a |c_a|^2 ||H||, c_a the world step of index axis a and ||H|| a bound on the
///   field's Hessian.
/// - Iso: a Gaussian blob defined in world space; every hit lies on its world sphere, Z is the
///   distance along the pixel's ray to P, the normal is the sphere's outward world normal, and
///   the hit count is the disc's area in pixels.

#include <scanvdb/render/Renderer.h>

#include <scanvdb/analysis/AnalyticScene.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace scanvdb::render;
using openvdb::Coord;
using openvdb::Vec3d;

namespace {

/// Index-to-world: world = origin + i c0 + j c1 + k c2.
struct Oblique {
    std::string name;
    Vec3d c[3];
    Vec3d origin;

    openvdb::math::Transform::Ptr transform() const {
        openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                m[a][b] = c[a][b]; // OpenVDB maps row vectors: row a is index axis a
        for (int b = 0; b < 3; ++b)
            m[3][b] = origin[b];
        return openvdb::math::Transform::createLinearTransform(m);
    }
    Vec3d toWorld(const Vec3d& ijk) const {
        return origin + c[0] * ijk[0] + c[1] * ijk[1] + c[2] * ijk[2];
    }
    /// The inverse map, by Cramer's rule.
    Vec3d toIndex(const Vec3d& w) const {
        const Vec3d d = w - origin;
        const double det = c[0].dot(c[1].cross(c[2]));
        return Vec3d(d.dot(c[1].cross(c[2])), c[0].dot(d.cross(c[2])), c[0].dot(c[1].cross(d))) /
               det;
    }
};

Vec3d rotate(const Vec3d& v) {
    // 35 degrees about z, then 20 about x, then 10 about y.
    const double a = 35 * M_PI / 180, b = 20 * M_PI / 180, g = 10 * M_PI / 180;
    Vec3d r(std::cos(a) * v[0] - std::sin(a) * v[1], std::sin(a) * v[0] + std::cos(a) * v[1], v[2]);
    r = Vec3d(r[0], std::cos(b) * r[1] - std::sin(b) * r[2],
              std::sin(b) * r[1] + std::cos(b) * r[2]);
    return Vec3d(std::cos(g) * r[0] + std::sin(g) * r[2], r[1],
                 -std::sin(g) * r[0] + std::cos(g) * r[2]);
}

std::vector<Oblique> obliqueMaps() {
    const Vec3d origin(3.0, -2.0, 5.0);
    const Oblique rotated{
        "rotated", {rotate({0.9, 0, 0}), rotate({0, 1.0, 0}), rotate({0, 0, 1.2})}, origin};
    Oblique mirrored = rotated;
    mirrored.name = "mirrored";
    mirrored.c[0] = -mirrored.c[0];
    // A gantry tilt: each slice shifted along y, so k runs off the slice normal.
    const Oblique sheared{"sheared", {{0.9, 0, 0}, {0, 1.0, 0}, {0, 0.45, 1.2}}, origin};
    return {rotated, mirrored, sheared};
}

class ObliqueGridTest : public ::testing::TestWithParam<Oblique> {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

double field(const Vec3d& w) {
    return std::sin(0.15 * w.x()) + 0.5 * std::cos(0.11 * w.y()) +
           0.3 * std::sin(0.07 * w.z() + 0.05 * w.x());
}
/// A bound on the spectral norm of field()'s Hessian (the sum of its rank-one terms' norms).
const double kHessianBound = 0.15 * 0.15 + 0.5 * 0.11 * 0.11 + 0.3 * (0.07 * 0.07 + 0.05 * 0.05);

/// The world box of the cells of index box [0, dims - 1].
openvdb::BBoxd cellBox(const Oblique& m, const Coord& dims) {
    openvdb::BBoxd box;
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3d ijk((corner & 1) ? dims[0] - 0.5 : -0.5, (corner & 2) ? dims[1] - 0.5 : -0.5,
                        (corner & 4) ? dims[2] - 0.5 : -0.5);
        box.expand(m.toWorld(ijk));
    }
    return box;
}

struct PlaneCheck {
    int hits = 0, expectedHits = 0, wrongHit = 0;
    double worstPlaneOffset = 0.0, worstValueError = 0.0;
};

/// Renders the slice of @a ss and checks every pixel against the documented raster at world
/// coordinate @a plane along ss.axis.
PlaneCheck checkPlane(const Oblique& m, const Coord& dims, const VolumeScene& scene,
                      const SliceSettings& ss, double plane) {
    RenderSettings s;
    s.mode = Mode::Slice;
    s.slice = ss;
    CameraSettings cs;
    const Camera camera(cs, scene.worldBounds());
    const Film film = renderImage(scene, camera, s);

    const int w = ss.axis, u = w == 0 ? 1 : 0, v = w == 2 ? 1 : 2;
    const double cell = std::min({m.c[0].length(), m.c[1].length(), m.c[2].length()});
    const openvdb::BBoxd box = cellBox(m, dims);
    const int countU = int(std::ceil((box.max()[u] - box.min()[u]) / cell - 1e-9));
    const int countV = int(std::ceil((box.max()[v] - box.min()[v]) / cell - 1e-9));
    EXPECT_EQ(film.width(), countU);
    EXPECT_EQ(film.height(), countV);
    EXPECT_DOUBLE_EQ(film.pixelAspect(), 1.0);
    PlaneCheck out;
    if (film.width() != countU || film.height() != countV)
        return out;
    const double cornerU = box.getCenter()[u] - 0.5 * countU * cell;
    const double cornerV = box.getCenter()[v] + 0.5 * countV * cell;
    for (int y = 0; y < countV; ++y) {
        for (int x = 0; x < countU; ++x) {
            Vec3d world;
            world[u] = cornerU + (x + 0.5) * cell;
            world[v] = cornerV - (y + 0.5) * cell;
            world[w] = plane;
            const Vec3d ijk = m.toIndex(world);
            bool inside = true, nearEdge = false;
            for (int a = 0; a < 3; ++a) {
                inside = inside && ijk[a] >= 0.0 && ijk[a] <= dims[a] - 1.0;
                nearEdge = nearEdge || std::abs(ijk[a]) < 1e-6 ||
                           std::abs(ijk[a] - (dims[a] - 1.0)) < 1e-6;
            }
            const PixelSample p = film.get(x, y);
            if (nearEdge)
                continue;
            out.expectedHits += inside;
            if (p.hit != inside) {
                ++out.wrongHit;
                continue;
            }
            if (!p.hit)
                continue;
            ++out.hits;
            const Vec3d pw(p.p[0], p.p[1], p.p[2]);
            out.worstPlaneOffset = std::max(out.worstPlaneOffset, (pw - world).length());
            out.worstValueError = std::max(out.worstValueError, std::abs(p.value - field(world)));
        }
    }
    return out;
}

TEST_P(ObliqueGridTest, SliceIsTheWorldPlaneOfTheField) {
    const Oblique& m = GetParam();
    const Coord dims(24, 20, 16);
    auto grid = scanvdb::analysis::sampleField(field, dims, m.transform(), -5.f);
    const VolumeScene scene(grid);
    double bound = 1e-5;
    for (const Vec3d& c : m.c)
        bound += 0.125 * c.lengthSqr() * kHessianBound;
    const openvdb::BBoxd box = cellBox(m, dims);
    for (int axis = 0; axis < 3; ++axis) {
        // --index N: the middle of the N-th of dims[axis] equal layers of the world box.
        const int n = dims[axis] / 3;
        SliceSettings ss;
        ss.axis = axis;
        ss.index = n;
        const double layer = (box.max()[axis] - box.min()[axis]) / dims[axis];
        PlaneCheck c = checkPlane(m, dims, scene, ss, box.min()[axis] + (n + 0.5) * layer);
        // --at: exactly that plane (here one through the box centre, off any voxel centre).
        ss.index.reset();
        ss.at = box.getCenter()[axis] + 0.37;
        const PlaneCheck at = checkPlane(m, dims, scene, ss, *ss.at);
        for (const PlaneCheck& r : {c, at}) {
            const std::string what = m.name + " axis " + std::to_string(axis);
            EXPECT_GT(r.hits, 100) << what;
            EXPECT_EQ(r.hits, r.expectedHits) << what;
            EXPECT_EQ(r.wrongHit, 0) << what;
            EXPECT_LT(r.worstPlaneOffset, 1e-4) << what;
            EXPECT_LE(r.worstValueError, bound) << what;
        }
        RecordProperty(m.name + "_axis" + std::to_string(axis) + "_value_error",
                       std::to_string(std::max(c.worstValueError, at.worstValueError)) +
                           " (bound " + std::to_string(bound) + ")");
    }
}

TEST_P(ObliqueGridTest, SliceOutsideTheWorldBoxIsRefused) {
    const Oblique& m = GetParam();
    const Coord dims(8, 8, 8);
    auto grid = scanvdb::analysis::sampleField(field, dims, m.transform());
    const VolumeScene scene(grid);
    RenderSettings s;
    s.mode = Mode::Slice;
    s.slice.axis = 2;
    s.slice.at = cellBox(m, dims).max()[2] + 0.1;
    const Camera camera(CameraSettings{}, scene.worldBounds());
    EXPECT_THROW(renderImage(scene, camera, s), scanvdb::ParameterError);
    s.slice.at.reset();
    s.slice.index = 8;
    EXPECT_THROW(renderImage(scene, camera, s), scanvdb::ParameterError);
}

TEST_P(ObliqueGridTest, IsoAovsAreTheWorldSphere) {
    const Oblique& m = GetParam();
    const Coord dims(33, 33, 33);
    const Vec3d centre = m.toWorld(Vec3d(16.0));
    const double sigma = 6.0;
    const float iso = 0.5f;
    const double radius = sigma * std::sqrt(-2.0 * std::log(double(iso)));
    auto grid = scanvdb::analysis::sampleField(
        [&](const Vec3d& w) { return std::exp(-(w - centre).lengthSqr() / (2 * sigma * sigma)); },
        dims, m.transform());
    const VolumeScene scene(grid);
    CameraSettings cs;
    cs.width = cs.height = 160;
    cs.eye = centre + Vec3d(-40.0, -60.0, 25.0);
    cs.lookAt = centre;
    cs.frame = 32.0; // 0.2 world units per pixel
    const Camera camera(cs, scene.worldBounds());
    for (Mode mode : {Mode::Iso, Mode::Normals, Mode::Phong}) {
        RenderSettings s;
        s.mode = mode;
        s.iso.iso = iso;
        const Film film = renderImage(scene, camera, s);
        const double disc = M_PI * radius * radius / (0.2 * 0.2);
        const std::string what = m.name + " " + std::string(kModeNames.name(mode));
        EXPECT_NEAR(double(film.hitCount()), disc, 0.02 * disc) << what;
        double radiusErr = 0.0, depthErr = 0.0, minDot = 1.0, normErr = 0.0;
        for (int y = 0; y < film.height(); ++y) {
            for (int x = 0; x < film.width(); ++x) {
                if (!film.hit(x, y))
                    continue;
                const PixelSample p = film.get(x, y);
                const Vec3d pw(p.p[0], p.p[1], p.p[2]);
                radiusErr = std::max(radiusErr, std::abs((pw - centre).length() - radius));
                // Z: the distance along the pixel's ray to the analytic sphere's first hit.
                const Ray ray = camera.pixelRay(x, y);
                const Vec3d oc = ray.eye() - centre;
                const double b = oc.dot(ray.dir()),
                             disc2 = b * b - oc.lengthSqr() + radius * radius;
                if (disc2 > 0.04) // not grazing: the depth of a tangent hit is ill-conditioned
                    depthErr = std::max(depthErr, std::abs(p.z - (-b - std::sqrt(disc2))));
                if (mode != Mode::Iso) {
                    const Vec3d n(p.n[0], p.n[1], p.n[2]);
                    normErr = std::max(normErr, std::abs(n.length() - 1.0));
                    minDot = std::min(minDot, n.dot((pw - centre).unitSafe()));
                }
            }
        }
        EXPECT_LT(radiusErr, 0.005) << what;
        EXPECT_LT(depthErr, 0.02) << what;
        if (mode != Mode::Iso) {
            EXPECT_LT(normErr, 1e-3) << what;
            EXPECT_GT(minDot, 0.9995) << what; // within 1.8 degrees of the analytic normal
        }
        RecordProperty(m.name + "_" + kModeNames.name(mode),
                       "radius " + std::to_string(radiusErr) + " depth " +
                           std::to_string(depthErr) + " min normal dot " + std::to_string(minDot));
    }
}

INSTANTIATE_TEST_SUITE_P(Maps, ObliqueGridTest, ::testing::ValuesIn(obliqueMaps()),
                         [](const auto& info) { return info.param.name; });

} // namespace
