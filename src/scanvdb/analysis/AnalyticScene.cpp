/// @file AnalyticScene.cpp
/// @brief The study's analytic scenes, their surface points and the exact ray crossings.

#include "scanvdb/analysis/AnalyticScene.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace scanvdb::analysis {

using openvdb::Coord;
using openvdb::Vec3d;

openvdb::math::Transform::Ptr scaleTranslate(const Vec3d& voxel, const Vec3d& origin) {
    auto xform = openvdb::math::Transform::createLinearTransform(1.0);
    xform->preScale(voxel);
    xform->postTranslate(origin);
    return xform;
}

AnalyticField gaussianBlob(const Vec3d& centre, double sigma, double iso) {
    const double inv2s2 = 1.0 / (2.0 * sigma * sigma);
    AnalyticField f;
    f.iso = iso;
    f.value = [=](const Vec3d& w) { return std::exp(-(w - centre).lengthSqr() * inv2s2); };
    f.gradient = [=](const Vec3d& w) {
        const Vec3d d = w - centre;
        return -2.0 * inv2s2 * std::exp(-d.lengthSqr() * inv2s2) * d;
    };
    return f;
}

AnalyticField marschnerLobb() {
    constexpr double alpha = 0.25, fM = 6.0, norm = 1.0 / (2.0 * (1.0 + alpha));
    AnalyticField f;
    f.iso = 0.5;
    f.value = [=](const Vec3d& w) {
        const double r = std::sqrt(w.x() * w.x() + w.y() * w.y());
        const double rho = std::cos(2.0 * M_PI * fM * std::cos(M_PI * r / 2.0));
        return (1.0 - std::sin(M_PI * w.z() / 2.0) + alpha * (1.0 + rho)) * norm;
    };
    f.gradient = [=](const Vec3d& w) {
        const double r = std::sqrt(w.x() * w.x() + w.y() * w.y());
        // d rho / dr divided by r, finite at r = 0 (sin(pi r / 2) / r -> pi / 2).
        const double sinc = r > 1e-12 ? std::sin(M_PI * r / 2.0) / r : M_PI / 2.0;
        const double drdr = std::sin(2.0 * M_PI * fM * std::cos(M_PI * r / 2.0)) * 2.0 * M_PI * fM *
                            (M_PI / 2.0) * sinc;
        return Vec3d(alpha * drdr * w.x() * norm, alpha * drdr * w.y() * norm,
                     -(M_PI / 2.0) * std::cos(M_PI * w.z() / 2.0) * norm);
    };
    return f;
}

namespace {

/// Grid cells of [0, dims-1] in world space, shrunk by @a margin voxels of @a voxel.
openvdb::BBoxd interiorBox(const openvdb::math::Transform& xform, const Coord& dims,
                           double margin) {
    const Vec3d lo = xform.indexToWorld(Vec3d(-0.5 + margin));
    const Vec3d hi = xform.indexToWorld(dims.asVec3d() - Vec3d(0.5 + margin));
    return openvdb::BBoxd(lo, hi);
}

AnalyticScene finish(std::string name, std::string description, AnalyticField truth,
                     const Coord& dims, openvdb::math::Transform::Ptr xform) {
    AnalyticScene s;
    s.name = std::move(name);
    s.description = std::move(description);
    s.truth = std::move(truth);
    s.grid = sampleField(s.truth, dims, xform);
    const Vec3d vs = xform->voxelSize();
    s.voxelUnit = std::min({vs.x(), vs.y(), vs.z()});
    s.interior = interiorBox(*xform, dims, 3.0);
    return s;
}

} // namespace

openvdb::FloatGrid::Ptr sampleField(const std::function<double(const Vec3d&)>& value,
                                    const Coord& dims, openvdb::math::Transform::Ptr xform,
                                    float background) {
    auto grid = openvdb::FloatGrid::create(background);
    grid->setTransform(xform);
    auto acc = grid->getAccessor();
    for (int i = 0; i < dims.x(); ++i)
        for (int j = 0; j < dims.y(); ++j)
            for (int k = 0; k < dims.z(); ++k) {
                const Coord ijk(i, j, k);
                acc.setValueOn(ijk, float(value(xform->indexToWorld(ijk))));
            }
    return grid;
}

openvdb::FloatGrid::Ptr sampleField(const AnalyticField& field, const Coord& dims,
                                    openvdb::math::Transform::Ptr xform) {
    return sampleField(field.value, dims, std::move(xform));
}

double gaussianBlobSigmaWorld(double sigmaVoxels, const Vec3d& voxelSize) {
    return sigmaVoxels * std::min({voxelSize.x(), voxelSize.y(), voxelSize.z()});
}

double gaussianBlobRadius(double sigmaVoxels, float iso, const Vec3d& voxelSize) {
    return gaussianBlobSigmaWorld(sigmaVoxels, voxelSize) * std::sqrt(-2.0 * std::log(double(iso)));
}

Vec3d gaussianBlobCentre(const Vec3d& centreIndex, const Vec3d& voxelSize, const Vec3d& origin) {
    return scaleTranslate(voxelSize, origin)->indexToWorld(centreIndex);
}

openvdb::FloatGrid::Ptr makeGaussianBlob(double sigmaVoxels, const Vec3d& centreIndex,
                                         const Coord& dims, const Vec3d& voxelSize,
                                         const Vec3d& origin) {
    auto xform = scaleTranslate(voxelSize, origin);
    const AnalyticField blob = gaussianBlob(xform->indexToWorld(centreIndex),
                                            gaussianBlobSigmaWorld(sigmaVoxels, voxelSize), 0.5);
    return sampleField(blob, dims, xform);
}

AnalyticScene makeGaussianSphere() {
    auto xform = scaleTranslate(Vec3d(1), Vec3d(0));
    return finish("sphere", "Gaussian blob, sigma 12 vox, iso 0.5 (R 14.1 vox), 64^3",
                  gaussianBlob(Vec3d(32.3, 31.7, 32.1), 12.0, 0.5), Coord(64), xform);
}

AnalyticScene makeAnisotropicSphere() {
    auto xform = scaleTranslate(Vec3d(1, 1, 2.5), Vec3d(0));
    return finish("aniso", "the sphere on 1 x 1 x 2.5 voxels, 64 x 64 x 26",
                  gaussianBlob(Vec3d(32.3, 31.7, 32.25), 12.0, 0.5), Coord(64, 64, 26), xform);
}

AnalyticScene makeNoisySphere(double sigmaNoise, unsigned seed) {
    AnalyticScene s = makeGaussianSphere();
    s.name = "noisy";
    s.description = "the sphere plus Gaussian noise, sd " +
                    std::to_string(sigmaNoise).substr(0, 5) + " (truth: the clean field)";
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigmaNoise);
    for (auto it = s.grid->beginValueOn(); it; ++it)
        it.setValue(float(*it + noise(rng)));
    return s;
}

AnalyticScene makeTorus() {
    const Vec3d c(35.6, 36.2, 19.7);
    const double R = 22.0, s = 5.0, inv2s2 = 1.0 / (2.0 * s * s);
    AnalyticField f;
    f.iso = 0.5;
    // d * grad(d) = ((rho - R) x / rho, (rho - R) y / rho, z): no singularity on the ring.
    auto dGradD = [=](const Vec3d& w) {
        const Vec3d p = w - c;
        const double rho = std::sqrt(p.x() * p.x() + p.y() * p.y());
        const double k = rho > 0.0 ? (rho - R) / rho : 0.0;
        return Vec3d(k * p.x(), k * p.y(), p.z());
    };
    f.value = [=](const Vec3d& w) { return std::exp(-dGradD(w).lengthSqr() * inv2s2); };
    f.gradient = [=](const Vec3d& w) {
        const Vec3d v = dGradD(w);
        return -2.0 * inv2s2 * std::exp(-v.lengthSqr() * inv2s2) * v;
    };
    return finish("torus", "Gaussian tube about a ring, R 22, s 5 vox, iso 0.5, 72 x 72 x 40", f,
                  Coord(72, 72, 40), scaleTranslate(Vec3d(1), Vec3d(0)));
}

AnalyticScene makeMarschnerLobb(int n) {
    const double h = 2.0 / double(n - 1);
    return finish("marschner-lobb",
                  "Marschner-Lobb f_M 6, alpha 0.25, " + std::to_string(n) + "^3, iso 0.5 (open)",
                  marschnerLobb(), Coord(n), scaleTranslate(Vec3d(h), Vec3d(-1)));
}

AnalyticScene makeThinShell() {
    const Vec3d c(24.3, 23.8, 24.1);
    const double Rs = 14.0, s = 0.5, inv2s2 = 1.0 / (2.0 * s * s);
    AnalyticField f;
    f.iso = 0.5;
    f.value = [=](const Vec3d& w) {
        const double e = (w - c).length() - Rs;
        return std::exp(-e * e * inv2s2);
    };
    f.gradient = [=](const Vec3d& w) {
        const Vec3d p = w - c;
        const double r = p.length();
        if (!(r > 0.0))
            return Vec3d(0);
        const double e = r - Rs;
        return -2.0 * inv2s2 * e * std::exp(-e * e * inv2s2) / r * p;
    };
    return finish("thin-shell", "spherical shell 1.18 vox thick (R 14, s 0.5 vox), 48^3", f,
                  Coord(48), scaleTranslate(Vec3d(1), Vec3d(0)));
}

std::vector<AnalyticScene> standardScenes() {
    std::vector<AnalyticScene> all;
    all.push_back(makeGaussianSphere());
    all.push_back(makeTorus());
    all.push_back(makeMarschnerLobb());
    all.push_back(makeThinShell());
    all.push_back(makeAnisotropicSphere());
    all.push_back(makeNoisySphere());
    return all;
}

std::vector<Vec3d> surfacePoints(const AnalyticField& field, const openvdb::BBoxd& box, int count,
                                 unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()),
        uy(box.min().y(), box.max().y()), uz(box.min().z(), box.max().z());
    std::vector<Vec3d> out;
    for (int attempt = 0; attempt < 50 * count && int(out.size()) < count; ++attempt) {
        Vec3d p(ux(rng), uy(rng), uz(rng));
        bool ok = false;
        for (int it = 0; it < 60; ++it) {
            const Vec3d g = field.gradient(p);
            const double g2 = g.lengthSqr(), r = field.value(p) - field.iso;
            if (!(g2 > 1e-30))
                break;
            const Vec3d dp = -r / g2 * g;
            // Newton steps longer than a few world units jump between sheets; give up.
            if (dp.length() > 4.0 * (box.extents().length() / 64.0))
                break;
            p += dp;
            if (dp.length() < 1e-10) {
                ok = true;
                break;
            }
        }
        if (ok && box.isInside(p))
            out.push_back(p);
    }
    return out;
}

std::optional<double> traceTrueSurface(const AnalyticField& field,
                                       const openvdb::math::Ray<double>& ray, double t0, double t1,
                                       double step, bool* startedInside) {
    if (startedInside)
        *startedInside = false;
    if (!(t1 >= t0) || !(step > 0.0))
        return std::nullopt;
    double ta = t0;
    double fa = field.value(ray(ta)) - field.iso;
    if (fa >= 0.0) {
        if (startedInside)
            *startedInside = true;
        return t0;
    }
    while (ta < t1) {
        const double tb = std::min(t1, ta + step);
        const double fb = field.value(ray(tb)) - field.iso;
        if (fb >= 0.0) {
            double lo = ta, hi = tb;
            for (int i = 0; i < 200 && hi - lo > 1e-12 * (1.0 + std::abs(hi)); ++i) {
                const double mid = 0.5 * (lo + hi);
                (field.value(ray(mid)) - field.iso >= 0.0 ? hi : lo) = mid;
            }
            return hi;
        }
        ta = tb;
    }
    return std::nullopt;
}

} // namespace scanvdb::analysis
