#include <scanvdb/render/Shading.h>

#include <algorithm>
#include <cmath>

namespace scanvdb::render {

Color3 shadePhong(const PhongParams& params, const openvdb::math::Vec3<double>& normal,
                  const openvdb::math::Vec3<double>& toEye) {
    openvdb::math::Vec3<double> n = normal;
    if (n.dot(toEye) < 0.0)
        n = -n;
    const double nDotL = std::max(n.dot(toEye), 0.0);
    const openvdb::math::Vec3<double> r = n * (2.0 * n.dot(toEye)) - toEye;
    const double rDotV = std::max(r.dot(toEye), 0.0);
    const float diffuse = float(params.ambient + nDotL);
    const float spec = float(std::pow(rDotV, double(params.shininess)));
    return params.diffuse * diffuse + params.specular * spec;
}

Color3 shadeNormal(const openvdb::math::Vec3<double>& normal) {
    return Color3(float(0.5 * (normal.x() + 1.0)), float(0.5 * (normal.y() + 1.0)),
                  float(0.5 * (normal.z() + 1.0)));
}

} // namespace scanvdb::render
