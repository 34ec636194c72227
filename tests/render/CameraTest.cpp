/// @file CameraTest.cpp
/// @brief Camera rays against hand-computed world points, and the EXR matrices against the
/// rays they describe.

#include <scanvdb/core/Error.h>
#include <scanvdb/render/Camera.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb::render;

namespace {

const openvdb::math::BBox<Vec3d> kBox(Vec3d(0, 0, 0), Vec3d(10, 20, 10));

/// p * M for a row vector with homogeneous divide, computed by hand (independent of the
/// matrix library's own convention).
Vec3d applyRowH(const openvdb::math::Mat4d& m, const Vec3d& p) {
    double out[4];
    for (int c = 0; c < 4; ++c)
        out[c] = p.x() * m(0, c) + p.y() * m(1, c) + p.z() * m(2, c) + m(3, c);
    return Vec3d(out[0] / out[3], out[1] / out[3], out[2] / out[3]);
}

} // namespace

TEST(Camera, OrthoRaysAreParallelAndHitTheirPixels) {
    CameraSettings s;
    s.width = 100;
    s.height = 50;
    s.frame = 10.0; // 0.1 world units per pixel
    const Camera cam(s, kBox);
    const Vec3d centre = kBox.getCenter();
    for (int j : {0, 17, 49}) {
        for (int i : {0, 42, 99}) {
            const Ray r = cam.pixelRay(i, j);
            // Default view: along +y, x right, z up.
            EXPECT_NEAR(r.dir().x(), 0.0, 1e-12);
            EXPECT_NEAR(r.dir().y(), 1.0, 1e-12);
            EXPECT_NEAR(r.dir().z(), 0.0, 1e-12);
            EXPECT_NEAR(r.eye().x(), centre.x() + (i + 0.5 - 50) * 0.1, 1e-9);
            EXPECT_NEAR(r.eye().z(), centre.z() - (j + 0.5 - 25) * 0.1, 1e-9);
            EXPECT_LT(r.eye().y(), kBox.min().y()); // starts outside the box
        }
    }
    EXPECT_DOUBLE_EQ(cam.frameWidth(), 10.0);
    EXPECT_DOUBLE_EQ(cam.frameHeight(), 5.0);
}

TEST(Camera, OrbitConventions) {
    CameraSettings s;
    s.azimuthDeg = 90.0;
    EXPECT_NEAR((Camera(s, kBox).forward() - Vec3d(-1, 0, 0)).length(), 0.0, 1e-12);
    s.azimuthDeg = 0.0;
    s.rotateDeg = -90.0; // the volume turns clockwise = the eye moves counter-clockwise
    EXPECT_NEAR((Camera(s, kBox).forward() - Vec3d(-1, 0, 0)).length(), 0.0, 1e-12);
    s.rotateDeg = 0.0;
    s.elevationDeg = 30.0;
    const Camera up(s, kBox);
    EXPECT_NEAR(up.forward().z(), -0.5, 1e-12);
    EXPECT_GT(up.up().z(), 0.0);
    EXPECT_NEAR(up.right().dot(Vec3d(1, 0, 0)), 1.0, 1e-12);
}

TEST(Camera, DefaultFramingSeesTheWholeBox) {
    for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
        CameraSettings s;
        s.projection = p;
        s.width = 64;
        s.height = 48;
        s.azimuthDeg = 33;
        s.elevationDeg = 21;
        const Camera cam(s, kBox);
        double maxEdge = 0.0;
        for (int c = 0; c < 8; ++c) {
            const Vec3d corner(c & 1 ? 10 : 0, c & 2 ? 20 : 0, c & 4 ? 10 : 0);
            double x, y;
            ASSERT_TRUE(cam.worldToRaster(corner, x, y));
            EXPECT_GE(x, 0.0);
            EXPECT_LE(x, 64.0);
            EXPECT_GE(y, 0.0);
            EXPECT_LE(y, 48.0);
            maxEdge = std::max({maxEdge, std::abs(x - 32) / 32, std::abs(y - 24) / 24});
        }
        EXPECT_GT(maxEdge, 0.6); // framed, not a speck
    }
}

TEST(Camera, MatricesMapPointsBackToTheirPixels) {
    for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
        CameraSettings s;
        s.projection = p;
        s.width = 80;
        s.height = 60;
        s.azimuthDeg = -50;
        s.elevationDeg = 35;
        s.zoom = 1.7;
        const Camera cam(s, kBox);
        const auto w2s = cam.worldToScreen();
        const auto w2c = cam.worldToCamera();
        const auto w2n = cam.worldToNDC();
        for (int j : {3, 30, 59}) {
            for (int i : {0, 41, 77}) {
                const Ray r = cam.pixelRay(i, j);
                const Vec3d world = r(25.0);
                const Vec3d screen = applyRowH(w2s, world);
                EXPECT_NEAR((screen.x() + 1) * 0.5 * 80, i + 0.5, 1e-6);
                EXPECT_NEAR((1 - screen.y()) * 0.5 * 60, j + 0.5, 1e-6);
                const Vec3d ndc = applyRowH(w2n, world);
                EXPECT_NEAR(ndc.x() * 80, i + 0.5, 1e-6);
                EXPECT_NEAR(ndc.y() * 60, j + 0.5, 1e-6);
                const Vec3d camPt = applyRowH(w2c, world);
                EXPECT_GT(camPt.z(), 0.0); // in front: +z is the viewing direction
                if (p == Projection::Perspective) {
                    EXPECT_NEAR(camPt.length(), 25.0, 1e-9); // distance from the eye
                }
            }
        }
        // The eye is the camera-space origin.
        if (p == Projection::Perspective) {
            EXPECT_NEAR(applyRowH(w2c, cam.eye()).length(), 0.0, 1e-9);
        }
    }
}

TEST(Camera, PerspectiveFieldOfView) {
    CameraSettings s;
    s.projection = Projection::Perspective;
    s.fovDeg = 60.0;
    s.width = s.height = 100;
    const Camera cam(s, kBox);
    const Ray top = cam.ray(50.0, 0.0);
    EXPECT_NEAR(std::acos(top.dir().dot(cam.forward())) * 180.0 / M_PI, 30.0, 1e-9);
    EXPECT_NEAR(cam.ray(50.0, 50.0).dir().dot(cam.forward()), 1.0, 1e-12);
}

TEST(Camera, ExplicitPlacement) {
    CameraSettings s;
    s.eye = Vec3d(5, 10, 50);
    s.lookAt = Vec3d(5, 10, 5);
    s.up = Vec3d(0, 1, 0);
    const Camera cam(s, kBox);
    EXPECT_NEAR((cam.forward() - Vec3d(0, 0, -1)).length(), 0.0, 1e-12);
    EXPECT_NEAR((cam.up() - Vec3d(0, 1, 0)).length(), 0.0, 1e-12);
    EXPECT_NEAR((cam.right() - Vec3d(1, 0, 0)).length(), 0.0, 1e-12); // seen from +z: x right
}

TEST(Camera, DegenerateSettingsThrow) {
    auto expectThrow = [](CameraSettings s) { EXPECT_THROW(Camera(s, kBox), scanvdb::Error); };
    CameraSettings s;
    s.width = 0;
    expectThrow(s);
    s = {};
    s.up = Vec3d(0, 1, 0); // parallel to the default view
    expectThrow(s);
    s = {};
    s.projection = Projection::Perspective;
    s.fovDeg = 0.0;
    expectThrow(s);
    s.fovDeg = 180.0;
    expectThrow(s);
    s.fovDeg = std::nan("");
    expectThrow(s);
    s = {};
    s.frame = 0.0;
    expectThrow(s);
    s = {};
    s.elevationDeg = 90.0;
    expectThrow(s);
    s = {};
    s.zoom = std::numeric_limits<double>::infinity();
    expectThrow(s);
    s = {};
    s.eye = s.lookAt = Vec3d(1, 2, 3);
    expectThrow(s);
    EXPECT_THROW(Camera(CameraSettings{}, openvdb::math::BBox<Vec3d>()), scanvdb::Error);
}
