#pragma once

/// @file Shading.h
/// @brief Colours of an iso-surface hit: white, normal and Phong pictures (docs/ORIGINS.md).
///
/// The light is attached to the camera (report 3.2): the light direction L and the view
/// direction V are both the unit vector from the hit toward the eye, so the picture stays lit
/// whichever way the volume is turned. All functions are pure and never throw.

#include <openvdb/math/Vec3.h>

namespace scanvdb::render {

using Color3 = openvdb::math::Vec3<float>;

struct PhongParams {
    /// A tan brown, the course project's choice.
    Color3 diffuse{0.82f, 0.64f, 0.45f};
    Color3 specular{1.f, 1.f, 1.f};
    float shininess = 40.f;
    /// Fraction of the diffuse colour seen where the light does not reach.
    float ambient = 0.1f;
};

/// color = ambient * diffuse + max(N.L, 0) * diffuse + max(R.V, 0)^shininess * specular,
/// with L = V = @a toEye and R = reflect(-L, N) = 2 (N.L) N - L. Not clamped: the film is
/// linear float and the 8-bit writers clamp.
/// @param normal unit normal; it is turned toward the eye first, since the headlight sees the
///        side it lights (a ray leaving a cavity sees the inner wall).
/// @param toEye  unit vector from the hit toward the eye (-ray direction)
Color3 shadePhong(const PhongParams& params, const openvdb::math::Vec3<double>& normal,
                  const openvdb::math::Vec3<double>& toEye);

/// The normal picture: (n + 1) / 2 per component, n the world outward unit normal.
Color3 shadeNormal(const openvdb::math::Vec3<double>& normal);

/// The iso picture: white wherever the ray hits.
inline Color3 shadeIso() {
    return Color3(1.f, 1.f, 1.f);
}

} // namespace scanvdb::render
