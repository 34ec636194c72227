#pragma once

/// @file Camera.h
/// @brief The pinhole and orthographic cameras of `scanvdb render`.
///
/// Conventions (chosen for head scans stored with index (i,j,k) = (column, row, slice), world
/// +y the image top of a slice and z the slice axis):
/// - The default view (azimuth 0, elevation 0) looks along world +y from the -y side, with
///   world +z up and world +x to the right: the front view of the course project's ray marcher
///   (docs/ORIGINS.md).
/// - Positive azimuth moves the eye counter-clockwise about the world z axis as seen from
///   above (+z): azimuth 90 looks along -x from the +x side. Positive elevation raises the eye
///   (it looks down); |elevation| must stay below 90.
/// - `rotate` is the course project's rotation about z: the volume turns by +rotate
/// (counter-clockwise
///   seen from above) about the vertical axis through the box centre, i.e. the eye moves by
///   -rotate in azimuth.
/// - Raster coordinates: x to the right, y down, pixel (i, j) covers [i, i+1) x [j, j+1), so its
///   centre is (i + 0.5, j + 0.5).
/// - Zoom F makes the picture F times larger in both projections (ortho: the frame shrinks;
///   perspective: the image plane narrows, the eye does not move).

#include <scanvdb/core/NameTable.h>

#include <openvdb/math/BBox.h>
#include <openvdb/math/Mat4.h>
#include <openvdb/math/Ray.h>
#include <openvdb/math/Vec3.h>

#include <optional>

namespace scanvdb::render {

enum class Projection { Orthographic, Perspective };
inline constexpr core::NameTable<Projection, 2> kProjectionNames{
    "projection",
    "projection",
    {{{Projection::Orthographic, "ortho"}, {Projection::Perspective, "persp"}}}};

using Vec3d = openvdb::math::Vec3<double>;
using Ray = openvdb::math::Ray<double>;

/// Everything the CLI lets a user say about the view. Unset optionals are derived from the
/// world bounding box of the scene.
struct CameraSettings {
    Projection projection = Projection::Orthographic;
    int width = 512;
    int height = 512;
    double azimuthDeg = 0.0;
    double elevationDeg = 0.0;
    double rotateDeg = 0.0;
    double zoom = 1.0;
    /// Vertical field of view of the perspective camera, in (0, 180) degrees.
    double fovDeg = 40.0;
    /// Orthographic frame width in world units; unset: fit the box.
    std::optional<double> frame;
    /// Explicit placement; each unset one is derived (lookAt: box centre, up: +z, eye: from
    /// the orbit angles at a distance that sees the whole box).
    std::optional<Vec3d> eye, lookAt, up;
    /// Empty border on each side of the fitted box, as a fraction of the box's extent.
    double margin = 0.05;
};

/// An immutable camera: rays for raster positions and the matrices that map back.
///
/// Matrices follow OpenEXR's standard attributes and Imath's M44f: ROW vectors, p' = p * M,
/// translation in the last row (OpenVDB's Mat4 uses the same layout, so the 16 values can be
/// copied in order).
/// - worldToCamera(): camera space is left-handed, origin at the eye, +x right, +y up, +z the
///   viewing direction (points in front have z > 0), as in OpenEXR and RenderMan.
/// - worldToScreen(): after the homogeneous divide, x and y run from -1 to +1 across the whole
///   image (x left to right, y bottom to top); z is 0 at the near and 1 at the far plane that
///   bracket the box. Pixel = ((x + 1) / 2 * width, (1 - y) / 2 * height).
/// - worldToNDC(): the same with x, y in [0, 1], y down (0,0 = upper left corner).
/// @note Thread safe: all members are const after construction.
class Camera {
public:
    /// Throws scanvdb::Error for degenerate settings: a size of 0 or above 32768, an up vector
    /// parallel to the view direction, a zero or non-finite frame or zoom, a fov outside
    /// (0, 180), |elevation| >= 90, eye == lookAt, or an empty box where one is needed.
    Camera(const CameraSettings& settings, const openvdb::math::BBox<Vec3d>& worldBounds);

    int width() const { return mWidth; }
    int height() const { return mHeight; }
    Projection projection() const { return mProjection; }

    /// The world ray through raster position (x, y) (see the raster convention above): unit
    /// direction, t in [0, inf) from the eye (perspective) or from the eye plane (ortho).
    Ray ray(double x, double y) const;
    /// The ray through the centre of pixel (i, j).
    Ray pixelRay(int i, int j) const { return ray(i + 0.5, j + 0.5); }

    /// Raster position of a world point; false when it is behind the eye.
    bool worldToRaster(const Vec3d& world, double& x, double& y) const;

    const Vec3d& eye() const { return mEye; }
    const Vec3d& forward() const { return mForward; }
    const Vec3d& right() const { return mRight; }
    const Vec3d& up() const { return mUp; }
    /// Orthographic frame width and height in world units (0 for perspective).
    double frameWidth() const { return mHalfW * 2.0; }
    double frameHeight() const { return mHalfH * 2.0; }

    openvdb::math::Mat4d worldToCamera() const;
    openvdb::math::Mat4d worldToScreen() const;
    openvdb::math::Mat4d worldToNDC() const;

private:
    /// What the constructor derives from the box before it places the camera.
    struct Framing {
        Vec3d centre, lookAt;
        double radius = 0.0; ///< of the box's bounding sphere
    };
    /// The steps of the constructor: the orthonormal basis, the frame and eye of each
    /// projection, and the near and far planes that bracket the box.
    void orient(const CameraSettings& s, const Vec3d& lookAt);
    void frameOrthographic(const CameraSettings& s, const openvdb::math::BBox<Vec3d>& bounds,
                           const Framing& f);
    void framePerspective(const CameraSettings& s, const Framing& f);
    void bracketDepth(const openvdb::math::BBox<Vec3d>& bounds, bool haveBox);

    Projection mProjection;
    int mWidth, mHeight;
    Vec3d mEye, mForward, mRight, mUp;
    /// Ortho: half frame extent in world units. Perspective: tangent of the half angles.
    double mHalfW, mHalfH;
    double mNear, mFar;
};

} // namespace scanvdb::render
