#include <scanvdb/render/Camera.h>

#include <scanvdb/core/Error.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace scanvdb::render {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kMaxSize = 32768;

bool finite(const Vec3d& v) {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

/// The 8 corners of @a box.
void corners(const openvdb::math::BBox<Vec3d>& box, Vec3d out[8]) {
    const Vec3d& a = box.min();
    const Vec3d& b = box.max();
    for (int c = 0; c < 8; ++c)
        out[c] = Vec3d((c & 1) ? b.x() : a.x(), (c & 2) ? b.y() : a.y(), (c & 4) ? b.z() : a.z());
}

/// Throws for settings no camera can honour, whatever the box (see Camera's constructor).
void validate(const CameraSettings& s) {
    if (s.width < 1 || s.height < 1 || s.width > kMaxSize || s.height > kMaxSize)
        throw ParameterError("width", "image size " + std::to_string(s.width) + "x" +
                                          std::to_string(s.height) + " is outside 1.." +
                                          std::to_string(kMaxSize));
    if (!std::isfinite(s.zoom) || s.zoom <= 0.0)
        throw ParameterError("zoom", "zoom must be a positive finite number");
    if (!std::isfinite(s.azimuthDeg) || !std::isfinite(s.elevationDeg) ||
        !std::isfinite(s.rotateDeg))
        throw Error("camera", "angles must be finite");
    if (s.projection == Projection::Perspective &&
        !(std::isfinite(s.fovDeg) && s.fovDeg > 0.0 && s.fovDeg < 180.0))
        throw ParameterError("fovDeg", "field of view must lie strictly between 0 and 180 degrees");
    if (s.frame && !(std::isfinite(*s.frame) && *s.frame > 0.0))
        throw ParameterError("frame", "frame width must be a positive finite number");
    if ((s.eye && !finite(*s.eye)) || (s.lookAt && !finite(*s.lookAt)) || (s.up && !finite(*s.up)))
        throw Error("camera", "eye, lookat and up must be finite");
}

/// The unit viewing direction: towards @a lookAt from the explicit eye, else from the orbit
/// angles.
Vec3d viewDirection(const CameraSettings& s, const Vec3d& lookAt) {
    if (s.eye) {
        Vec3d forward = lookAt - *s.eye;
        if (forward.length() <= 1e-12 * std::max(1.0, lookAt.length()))
            throw ParameterError("eye", "eye and lookat coincide");
        forward.normalize();
        return forward;
    }
    if (std::abs(s.elevationDeg) >= 90.0)
        throw ParameterError("elevationDeg",
                             "elevation must lie strictly between -90 and 90 degrees");
    const double az = (s.azimuthDeg - s.rotateDeg) * kDegToRad;
    const double el = s.elevationDeg * kDegToRad;
    return Vec3d(-std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), -std::sin(el));
}

} // namespace

Camera::Camera(const CameraSettings& s, const openvdb::math::BBox<Vec3d>& bounds)
    : mProjection(s.projection), mWidth(s.width), mHeight(s.height) {
    validate(s);
    const bool haveBox = !bounds.empty() && finite(bounds.min()) && finite(bounds.max());
    if (!haveBox && !(s.eye && s.lookAt && (s.frame || s.projection == Projection::Perspective)))
        throw Error("camera", "nothing to frame: the scene's bounding box is empty");
    Framing f;
    f.centre = haveBox ? bounds.getCenter() : *s.lookAt;
    f.radius = haveBox ? 0.5 * (bounds.max() - bounds.min()).length() : 0.0;
    f.lookAt = s.lookAt ? *s.lookAt : f.centre;
    orient(s, f.lookAt);
    if (mProjection == Projection::Orthographic)
        frameOrthographic(s, bounds, f);
    else
        framePerspective(s, f);
    bracketDepth(bounds, haveBox);
}

void Camera::orient(const CameraSettings& s, const Vec3d& lookAt) {
    mForward = viewDirection(s, lookAt);
    const Vec3d upHint = s.up ? *s.up : Vec3d(0, 0, 1);
    if (upHint.length() <= 0.0)
        throw ParameterError("up", "up vector is zero");
    mRight = mForward.cross(upHint);
    if (mRight.length() <= 1e-9 * upHint.length())
        throw ParameterError("up", "up vector is parallel to the viewing direction");
    mRight.normalize();
    mUp = mRight.cross(mForward);
    mUp.normalize();
}

void Camera::frameOrthographic(const CameraSettings& s, const openvdb::math::BBox<Vec3d>& bounds,
                               const Framing& f) {
    const double aspect = double(mWidth) / double(mHeight);
    if (s.frame) {
        mHalfW = 0.5 * *s.frame / s.zoom;
    } else {
        Vec3d c[8];
        corners(bounds, c);
        double hx = 0.0, hy = 0.0;
        for (const Vec3d& p : c) {
            hx = std::max(hx, std::abs((p - f.lookAt).dot(mRight)));
            hy = std::max(hy, std::abs((p - f.lookAt).dot(mUp)));
        }
        mHalfW = std::max(hx, hy * aspect) * (1.0 + 2.0 * s.margin) / s.zoom;
    }
    if (!(mHalfW > 0.0) || !std::isfinite(mHalfW))
        throw Error("camera", "the orthographic frame is empty (zero-size box?)");
    mHalfH = mHalfW / aspect;
    // Rays start on a plane outside the box so that nothing in it is behind them.
    const double offCentre = (f.lookAt - f.centre).length();
    mEye = s.eye ? *s.eye : f.lookAt - mForward * (2.0 * f.radius + offCentre + 1.0);
}

void Camera::framePerspective(const CameraSettings& s, const Framing& f) {
    const double aspect = double(mWidth) / double(mHeight);
    const double t0 = std::tan(0.5 * s.fovDeg * kDegToRad);
    const double tMin = std::min(t0, t0 * aspect);
    // The bounding sphere fits the narrower half angle, with the margin.
    const double dist = (f.radius * (1.0 + 2.0 * s.margin)) / std::sin(std::atan(tMin));
    const double offCentre = (f.lookAt - f.centre).length();
    mEye = s.eye ? *s.eye : f.lookAt - mForward * (dist + offCentre);
    mHalfH = t0 / s.zoom;
    mHalfW = mHalfH * aspect;
}

void Camera::bracketDepth(const openvdb::math::BBox<Vec3d>& bounds, bool haveBox) {
    double dmin = 0.0, dmax = 1.0;
    if (haveBox) {
        Vec3d c[8];
        corners(bounds, c);
        dmin = dmax = (c[0] - mEye).dot(mForward);
        for (const Vec3d& p : c) {
            const double d = (p - mEye).dot(mForward);
            dmin = std::min(dmin, d);
            dmax = std::max(dmax, d);
        }
    }
    if (mProjection == Projection::Perspective)
        dmin = std::max(dmin, 1e-4 * std::max(dmax, 1e-6));
    mNear = dmin;
    mFar = dmax > dmin ? dmax : dmin + 1.0;
}

Ray Camera::ray(double x, double y) const {
    const double u = 2.0 * x / mWidth - 1.0;
    const double v = 1.0 - 2.0 * y / mHeight;
    if (mProjection == Projection::Orthographic)
        return Ray(mEye + mRight * (u * mHalfW) + mUp * (v * mHalfH), mForward);
    Vec3d dir = mForward + mRight * (u * mHalfW) + mUp * (v * mHalfH);
    dir.normalize();
    return Ray(mEye, dir);
}

bool Camera::worldToRaster(const Vec3d& world, double& x, double& y) const {
    const Vec3d d = world - mEye;
    double u = d.dot(mRight), v = d.dot(mUp);
    const double z = d.dot(mForward);
    if (mProjection == Projection::Perspective) {
        if (z <= 0.0)
            return false;
        u /= z;
        v /= z;
    }
    x = (u / mHalfW + 1.0) * 0.5 * mWidth;
    y = (1.0 - v / mHalfH) * 0.5 * mHeight;
    return true;
}

openvdb::math::Mat4d Camera::worldToCamera() const {
    const Vec3d &r = mRight, &u = mUp, &f = mForward;
    return openvdb::math::Mat4d(r.x(), u.x(), f.x(), 0.0, r.y(), u.y(), f.y(), 0.0, r.z(), u.z(),
                                f.z(), 0.0, -mEye.dot(r), -mEye.dot(u), -mEye.dot(f), 1.0);
}

openvdb::math::Mat4d Camera::worldToScreen() const {
    const double n = mNear, f = mFar;
    openvdb::math::Mat4d proj;
    if (mProjection == Projection::Orthographic) {
        proj = openvdb::math::Mat4d(1.0 / mHalfW, 0.0, 0.0, 0.0, 0.0, 1.0 / mHalfH, 0.0, 0.0, 0.0,
                                    0.0, 1.0 / (f - n), 0.0, 0.0, 0.0, -n / (f - n), 1.0);
    } else {
        proj = openvdb::math::Mat4d(1.0 / mHalfW, 0.0, 0.0, 0.0, 0.0, 1.0 / mHalfH, 0.0, 0.0, 0.0,
                                    0.0, f / (f - n), 1.0, 0.0, 0.0, -f * n / (f - n), 0.0);
    }
    return worldToCamera() * proj;
}

openvdb::math::Mat4d Camera::worldToNDC() const {
    const openvdb::math::Mat4d toNdc(0.5, 0.0, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
                                     0.5, 0.5, 0.0, 1.0);
    return worldToScreen() * toNdc;
}

} // namespace scanvdb::render
