/// @file IsoIntersector.cpp
/// @brief Space-skipping march, exact trilinear cell walk and bracketed refinement.

#include <scanvdb/render/IsoIntersector.h>

#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Kernels.h>

#include "scanvdb/core/Error.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

namespace scanvdb::render {

namespace {

/// @a c times 2^@a log2: a left shift of a negative coordinate is undefined behaviour.
inline openvdb::Coord scaled(const openvdb::Coord& c, int log2) {
    return openvdb::Coord(c.x() * (1 << log2), c.y() * (1 << log2), c.z() * (1 << log2));
}

constexpr double Inf = std::numeric_limits<double>::infinity();

/// A root in [x0, x1] of a function that crosses zero upwards there (g(x0) < 0 <= g(x1)): the
/// first where g is monotone on the interval. Returns the bracket's upper end (g >= 0) once
/// the bracket is at most @a tol wide, or after @a maxIter steps. Regula falsi with the
/// Anderson-Bjorck scaling: when one end stays twice in a row, its value is scaled by
/// 1 - g(new) / g(replaced) (by one half, as in the Illinois variant, where that is not
/// positive). Each new point keeps an eighth of the tolerance from both ends, so that once one end
/// has converged the next point lands across the root and closes the bracket, instead of the far
/// end creeping in (docs/BENCHMARKS.md, "Before and after: the root search").
template <typename Func>
double andersonBjorck(Func g, double x0, double g0, double x1, double g1, double tol, int maxIter);

/// A 3D DDA over cubic cells of edge 2^Log2 voxels along an index ray, visiting each cell the
/// ray crosses in [t0, t1] with its entry and exit parameters, in order. Robust to zero
/// direction components; bounded by a step count so it always terminates.
template <int Log2> class CellWalk {
public:
    /// @a invDir: 1 / @a dir per axis (multiplied where a DDA divides, once per ray).
    CellWalk(const openvdb::Vec3d& origin, const openvdb::Vec3d& dir, const openvdb::Vec3d& invDir,
             double t0, double t1);
    /// The current cell and its span; false once past t1.
    bool valid() const { return mT < mT1 && mSteps >= 0; }
    const openvdb::Coord& cell() const { return mCell; }
    double tEnter() const { return mT; }
    double tExit() const { return std::min(mT1, std::min(mNext[0], std::min(mNext[1], mNext[2]))); }
    void step();

private:
    openvdb::Coord mCell;
    int mStep[3];
    double mNext[3], mDelta[3];
    double mT, mT1;
    int mSteps;
};

} // namespace

IsoIntersector::IsoIntersector(const VolumeScene& scene, const IsoSettings& settings)
    : mScene(&scene), mMap(scene.grid().transform().baseMap()), mSettings(settings),
      mAcc(scene.grid().getConstAccessor()), mLinear(scene) {
    if (!(mSettings.step > 0.0) || !std::isfinite(mSettings.step))
        mSettings.step = 0.5;
    mSettings.step = std::max(mSettings.step, 1e-3);
    mSettings.fixedSteps = std::max(mSettings.fixedSteps, 1);
    if (mSettings.marchFilter == FilterKind::BSpline ||
        mSettings.refineFilter == FilterKind::BSpline) {
        mCoeffAcc = std::make_unique<CoefficientAccessor>(scene.bsplineCoefficients());
    }
    if (mSettings.march == March::Hdda)
        mTopoAcc = std::make_unique<openvdb::tree::ValueAccessor<const openvdb::BoolTree>>(
            scene.dilatedTopology());
}

IsoIntersector::IsoIntersector(const IsoIntersector& other)
    : mScene(other.mScene), mMap(other.mMap), mSettings(other.mSettings),
      mAcc(other.mScene->grid().getConstAccessor()), mLinear(other.mLinear) {
    if (other.mCoeffAcc) {
        mCoeffAcc = std::make_unique<CoefficientAccessor>(mScene->bsplineCoefficients());
    }
    if (other.mTopoAcc)
        mTopoAcc = std::make_unique<openvdb::tree::ValueAccessor<const openvdb::BoolTree>>(
            mScene->dilatedTopology());
}

IsoIntersector::~IsoIntersector() = default;

std::optional<IsoHit> IsoIntersector::intersect(const Ray& worldRay, int* samples,
                                                const Ray::TimeSpan* reach) {
    mCount = 0;
    mNextSample = 0.0;
    struct CountOnExit {
        int* out;
        const int& count;
        ~CountOnExit() {
            if (out)
                *out += count;
        }
    } countOnExit{samples, mCount};

    if (mScene->empty())
        return std::nullopt;
    IndexRay ray;
    if (!toIndex(worldRay, ray))
        return std::nullopt;
    const auto& xform = mScene->grid().transform();

    double t0 = worldRay.t0(), t1 = worldRay.t1();
    if (std::isnan(t0) || std::isnan(t1))
        return std::nullopt;
    if (!clipToBox(ray, t0, t1))
        return std::nullopt;

    // March from the box entry (local parameter u = t - t0): a far eye (1e30 away) would
    // otherwise leave no precision for the steps, and OpenVDB's DDA stalls when t + dt == t.
    const double tBase = t0;
    ray.origin += tBase * ray.dir;
    t1 -= tBase;
    t0 = 0.0;

    const float iso = mSettings.iso;
    auto makeHit = [&](double u, bool inside) {
        IsoHit hit;
        hit.t = tBase + u;
        hit.index = ray.origin + u * ray.dir;
        hit.world = xform.indexToWorld(hit.index);
        hit.enteredInside = inside;
        return hit;
    };

    // The first point may already be inside the surface. Where the march is trilinear and the
    // widened range of the block there lies below iso it cannot be (a trilinear sample is a
    // mix of its cell's corners, which that range covers), and most rays enter in such a
    // block: they skip the sample.
    if (mSettings.marchFilter != FilterKind::Linear ||
        mScene->blockRange(openvdb::Coord::floor(ray.origin)).max >= iso) {
        if (sample(mSettings.marchFilter, ray.origin) >= iso)
            return makeHit(0.0, true);
        mNextSample = 1.0; // the march's first sample (u = 0) is this one
    }

    const bool exactCells =
        mSettings.refine == Refine::Exact && mSettings.refineFilter == FilterKind::Linear;
    std::optional<double> t;
    if (mSettings.march == March::Fixed) {
        t = marchSpan(ray, t0, t1, t1, (t1 - t0) / mSettings.fixedSteps);
    } else if (mSettings.march == March::HddaRange && !exactCells) {
        double uStart = 0.0, uStop = t1;
        if (reach) {
            // A voxel of slack, and far more than the rounding of parameters this large.
            const double slack = 1.0 / ray.speed + 1e-9 * (std::abs(reach->t0) +
                                                           std::abs(reach->t1) + std::abs(tBase));
            uStart = std::max(0.0, reach->t0 - tBase - slack);
            uStop = std::min(t1, reach->t1 - tBase + slack);
        }
        if (uStart <= uStop)
            t = marchRanges(ray, t1, mSettings.step / ray.speed, uStart, uStop);
    } else {
        collectSpans(ray, t0, t1);
        const double dt = mSettings.step / ray.speed;
        for (const auto& span : mSpans) {
            t = exactCells ? walkCells(ray, span.t0, span.t1)
                           : marchSpan(ray, span.t0, span.t1, t1, dt);
            if (t)
                break;
        }
    }
    if (!t || !std::isfinite(*t))
        return std::nullopt;
    return makeHit(*t, false);
}

double IsoIntersector::sample(FilterKind kind, const openvdb::Vec3d& p) {
    ++mCount;
    switch (kind) {
    case FilterKind::Linear:
        return mLinear.sample(p);
    case FilterKind::CatmullRom:
    case FilterKind::Smooth:
        return sampleCubic(kind, mAcc, p);
    case FilterKind::BSpline:
        return sampleCubic(kind, *mCoeffAcc, p);
    }
    return -FLT_MAX;
}

template <typename Accessor>
double IsoIntersector::sampleCubic(FilterKind kind, const Accessor& acc, const openvdb::Vec3d& p) {
    openvdb::Vec3d t;
    const openvdb::Coord cell = kernels::cellOf(p, t);
    ++mCounts.cubicSamples;
    if (cell != mCubicCell || kind != mCubicKind) {
        ++mCounts.cubicLoads;
        loadBlock(acc, cell.offsetBy(-1), 4, mCubicBlock);
        mCubicCell = cell;
        mCubicKind = kind;
    }
    return sampleBlock(kind, mCubicBlock, t);
}

bool IsoIntersector::toIndex(const Ray& worldRay, IndexRay& ray) const {
    const openvdb::Vec3d& eye = worldRay.eye();
    const openvdb::Vec3d& dir = worldRay.dir();
    if (!eye.isFinite() || !dir.isFinite() || dir.lengthSqr() == 0.0)
        return false;
    ray.origin = mScene->grid().transform().worldToIndex(eye);
    ray.dir = mMap->applyInverseJacobian(dir);
    ray.speed = ray.dir.length();
    for (int a = 0; a < 3; ++a)
        ray.invDir[a] = ray.dir[a] != 0.0 ? 1.0 / ray.dir[a] : 0.0; // 0: the walks never use it
    return ray.origin.isFinite() && ray.dir.isFinite() && ray.speed > 0.0;
}

bool IsoIntersector::clipToBox(const IndexRay& ray, double& t0, double& t1) const {
    const openvdb::CoordBBox box = mScene->indexBounds();
    for (int a = 0; a < 3; ++a) {
        const double lo = box.min()[a] - 0.5, hi = box.max()[a] + 0.5;
        if (ray.dir[a] == 0.0) {
            if (ray.origin[a] < lo || ray.origin[a] > hi)
                return false;
            continue;
        }
        double ta = (lo - ray.origin[a]) / ray.dir[a], tb = (hi - ray.origin[a]) / ray.dir[a];
        if (ta > tb)
            std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t0 <= t1 && std::isfinite(t0) && std::isfinite(t1);
}

void IsoIntersector::collectSpans(const IndexRay& ray, double t0, double t1) {
    mSpans.clear();
    if (mSettings.march == March::Hdda) {
        using Hdda = openvdb::math::VolumeHDDA<openvdb::BoolTree, Ray, 2>;
        // OpenVDB's Ray::setTimes asserts positive times, and the march starts at the box
        // entry, t = 0: hand it the same line parameterised from one step earlier.
        constexpr double Shift = 1.0;
        Ray iray(ray.origin - Shift * ray.dir, ray.dir, t0 + Shift, t1 + Shift);
        Hdda hdda;
        hdda.hits(iray, *mTopoAcc, mSpans);
        for (auto& span : mSpans) {
            span.t0 = std::max(span.t0 - Shift, t0);
            span.t1 = std::min(span.t1 - Shift, t1);
        }
        return;
    }
    const float iso = mSettings.iso;
    for (CellWalk<VolumeScene::BlockLog2> walk(ray.origin, ray.dir, ray.invDir, t0, t1);
         walk.valid(); walk.step()) {
        const VolumeScene::Range r =
            mScene->blockRange(scaled(walk.cell(), VolumeScene::BlockLog2));
        if (!(r.min < iso && r.max >= iso))
            continue;
        const double a = walk.tEnter(), b = walk.tExit();
        if (!mSpans.empty() && mSpans.back().t1 >= a) {
            mSpans.back().t1 = b;
        } else {
            mSpans.emplace_back(a, b);
        }
    }
}

std::optional<double> IsoIntersector::marchRanges(const IndexRay& ray, double tEnd, double dt,
                                                  double uStart, double uStop) {
    constexpr int BlockLog2 = VolumeScene::BlockLog2, SubLog2 = VolumeScene::SubLog2;
    constexpr int M = VolumeScene::SubPerBlock;
    if (!(dt > 0.0))
        return std::nullopt;
    const float iso = mSettings.iso;
    // Sub-block ranges bound the trilinear interpolant only (cubics overshoot their voxels).
    const bool fine = mSettings.marchFilter == FilterKind::Linear;
    for (CellWalk<BlockLog2> blocks(ray.origin, ray.dir, ray.invDir, uStart, uStop); blocks.valid();
         blocks.step()) {
        const openvdb::Coord origin = scaled(blocks.cell(), BlockLog2);
        const VolumeScene::Range* sub = nullptr;
        const VolumeScene::Range r = mScene->blockRange(origin, &sub);
        ++mCounts.blockSteps;
        if (!(r.min < iso && r.max >= iso))
            continue;
        const double a = blocks.tEnter(), b = blocks.tExit();
        if (!fine)
            sub = nullptr;
        // The trilinear interpolant stays below iso throughout the block: nothing to walk.
        if (sub && !(sub[VolumeScene::SubCount].max >= iso))
            continue;
        if (!sub) {
            if (auto t = marchSpan(ray, a, b, tEnd, dt))
                return t;
            continue;
        }
        const openvdb::Coord first = scaled(blocks.cell(), BlockLog2 - SubLog2);
        for (CellWalk<SubLog2> cells(ray.origin, ray.dir, ray.invDir, a, b); cells.valid();
             cells.step()) {
            ++mCounts.subBlockSteps;
            // Rounding may put the walk's cell just outside the block: clamp (the ranges'
            // one-voxel slack covers such samples).
            const openvdb::Coord c = cells.cell() - first;
            const int i = std::clamp(c.x(), 0, M - 1), j = std::clamp(c.y(), 0, M - 1),
                      k = std::clamp(c.z(), 0, M - 1);
            // Only sub-blocks wholly below iso are skipped: one wholly above may follow a
            // straddling one whose short span held no sample, and its first sample is the hit.
            if (!(sub[(i * M + j) * M + k].max >= iso))
                continue;
            if (auto t = marchSpan(ray, cells.tEnter(), cells.tExit(), tEnd, dt))
                return t;
        }
    }
    return std::nullopt;
}

std::optional<double> IsoIntersector::marchSpan(const IndexRay& ray, double a, double b,
                                                double tEnd, double dt) {
    if (!(dt > 0.0) || !(b >= a))
        return std::nullopt;
    const float iso = mSettings.iso;
    const FilterKind kind = mSettings.marchFilter;
    // A sample on the face between two spans belongs to both (on an axis-aligned view every
    // sub-block face holds one): take it once. The same point gives the same value, which was
    // below iso or the march would have stopped there.
    for (double i = std::max(mNextSample, std::ceil(a / dt));; i += 1.0) {
        double tb = i * dt;
        const bool last = tb >= tEnd;
        if (last)
            tb = tEnd;
        if (tb > b)
            break;
        mNextSample = i + 1.0;
        const double fb = sample(kind, ray.origin + tb * ray.dir);
        if (fb >= iso) {
            const double ta = i > 0.0 ? std::min((i - 1.0) * dt, tb) : tb;
            return refine(ray, ta, tb, fb, 0.0, tEnd);
        }
        if (last)
            break;
    }
    return std::nullopt;
}

std::optional<double> IsoIntersector::walkCells(const IndexRay& ray, double t0, double t1) {
    for (CellWalk<0> walk(ray.origin, ray.dir, ray.invDir, t0, t1); walk.valid(); walk.step()) {
        if (auto t = cellRoot(ray, walk.cell(), walk.tEnter(), walk.tExit()))
            return t;
    }
    return std::nullopt;
}

std::optional<double> IsoIntersector::cellRoot(const IndexRay& ray, const openvdb::Coord& cell,
                                               double ta, double tb) {
    ++mCount;
    const double iso = mSettings.iso;
    float b[8];
    loadBlock(mAcc, cell, 2, b);
    double c[8], lo = Inf, hi = -Inf;
    for (int i = 0; i < 8; ++i) {
        c[i] = double(b[i]) - iso;
        lo = std::min(lo, c[i]);
        hi = std::max(hi, c[i]);
    }
    if (hi < 0.0)
        return std::nullopt;
    if (lo >= 0.0)
        return ta;

    // The trilinear interpolant along p(ta + u) = a + u d is a cubic in u: expand each
    // corner's product of three linear weights.
    const openvdb::Vec3d a = ray.origin + ta * ray.dir - cell.asVec3d();
    const openvdb::Vec3d& d = ray.dir;
    double k0 = 0, k1 = 0, k2 = 0, k3 = 0;
    for (int i = 0; i < 8; ++i) {
        const int ix = (i >> 2) & 1, iy = (i >> 1) & 1, iz = i & 1;
        const double p0 = ix ? a.x() : 1.0 - a.x(), p1 = ix ? d.x() : -d.x();
        const double q0 = iy ? a.y() : 1.0 - a.y(), q1 = iy ? d.y() : -d.y();
        const double r0 = iz ? a.z() : 1.0 - a.z(), r1 = iz ? d.z() : -d.z();
        k0 += c[i] * p0 * q0 * r0;
        k1 += c[i] * (p1 * q0 * r0 + p0 * q1 * r0 + p0 * q0 * r1);
        k2 += c[i] * (p1 * q1 * r0 + p1 * q0 * r1 + p0 * q1 * r1);
        k3 += c[i] * p1 * q1 * r1;
    }
    auto g = [&](double u) { return ((k3 * u + k2) * u + k1) * u + k0; };
    const double len = tb - ta;
    const double g0 = g(0.0);
    if (g0 >= 0.0)
        return ta;

    // Split [0, len] at the cubic's extrema (roots of 3 k3 u^2 + 2 k2 u + k1) into monotone
    // pieces; the first piece whose end is at/above zero holds the first root.
    double cuts[4];
    int n = 0;
    cuts[n++] = 0.0;
    {
        const double A = 3.0 * k3, B = 2.0 * k2, C = k1;
        double r[2];
        int nr = 0;
        if (A == 0.0) {
            if (B != 0.0)
                r[nr++] = -C / B;
        } else {
            const double disc = B * B - 4.0 * A * C;
            if (disc >= 0.0) {
                const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
                r[nr++] = q / A;
                if (q != 0.0)
                    r[nr++] = C / q;
            }
        }
        if (nr == 2 && r[0] > r[1])
            std::swap(r[0], r[1]);
        for (int i = 0; i < nr; ++i) {
            if (std::isfinite(r[i]) && r[i] > 0.0 && r[i] < len)
                cuts[n++] = r[i];
        }
    }
    cuts[n++] = len;
    const double tol = 1e-9 / ray.speed;
    double x0 = 0.0, y0 = g0;
    for (int i = 1; i < n; ++i) {
        const double x1 = cuts[i], y1 = g(x1);
        if (y1 >= 0.0)
            return ta + andersonBjorck(g, x0, y0, x1, y1, tol, 100);
        x0 = x1;
        y0 = y1;
    }
    return std::nullopt;
}

double IsoIntersector::refine(const IndexRay& ray, double a, double b, double fb, double tMin,
                              double tMax) {
    const Refine mode = mSettings.refine;
    if (mode == Refine::None)
        return b;
    if (mode == Refine::Exact && mSettings.refineFilter == FilterKind::Linear) {
        if (auto t = walkCells(ray, a, b))
            return *t;
        return b;
    }
    const float iso = mSettings.iso;
    const FilterKind kind = mSettings.refineFilter;
    auto f = [&](double t) { return sample(kind, ray.origin + t * ray.dir) - iso; };

    // The march bracket holds a crossing of the march filter; the refine filter's surface is
    // near it but may lie just outside: widen the bracket in quarter-voxel steps up to 4
    // voxels, and keep the march filter's bracket if that finds none.
    double ga = 0.0, gb = fb - iso;
    bool bracketed = true;
    if (kind == mSettings.marchFilter) {
        // The sample before the crossing may have been skipped (its value was known to be
        // below iso): take it now.
        ga = sample(kind, ray.origin + a * ray.dir) - iso;
        bracketed = ga < 0.0;
    } else {
        ga = f(a);
        gb = f(b);
        const double h = 0.25 / ray.speed;
        for (int i = 0; i < 16 && gb < 0.0 && b < tMax; ++i) {
            a = b;
            ga = gb;
            b = std::min(b + h, tMax);
            gb = f(b);
        }
        for (int i = 0; i < 16 && ga >= 0.0 && a > tMin; ++i) {
            b = a;
            gb = ga;
            a = std::max(a - h, tMin);
            ga = f(a);
        }
        bracketed = ga < 0.0 && gb >= 0.0;
    }
    if (!bracketed)
        return b;
    switch (mode) {
    case Refine::Secant:
        return a + (b - a) * (-ga / (gb - ga));
    case Refine::Bisect:
        for (int i = 0; i < 10; ++i) {
            const double m = 0.5 * (a + b);
            const double gm = f(m);
            if (gm >= 0.0) {
                b = m;
            } else {
                a = m;
            }
        }
        return b;
    default:
        return andersonBjorck(f, a, ga, b, gb, 1e-6 / ray.speed, 60);
    }
}

namespace {

template <typename Func>
double andersonBjorck(Func g, double x0, double g0, double x1, double g1, double tol, int maxIter) {
    if (g1 == 0.0)
        return x1;
    int side = 0;
    for (int i = 0; i < maxIter && std::abs(x1 - x0) > tol; ++i) {
        const double denom = g1 - g0;
        double x = denom != 0.0 ? x0 - g0 * (x1 - x0) / denom : 0.5 * (x0 + x1);
        if (!(x > std::min(x0, x1) && x < std::max(x0, x1)))
            x = 0.5 * (x0 + x1);
        x = std::clamp(x, std::min(x0, x1) + 0.125 * tol, std::max(x0, x1) - 0.125 * tol);
        const double gx = g(x);
        if (gx >= 0.0) {
            if (gx == 0.0)
                return x;
            if (side == 1) {
                const double m = 1.0 - gx / g1;
                g0 *= m > 0.0 ? m : 0.5;
            }
            x1 = x;
            g1 = gx;
            side = 1;
        } else {
            if (side == -1) {
                const double m = 1.0 - gx / g0;
                g1 *= m > 0.0 ? m : 0.5;
            }
            x0 = x;
            g0 = gx;
            side = -1;
        }
    }
    return x1;
}

template <int Log2>
CellWalk<Log2>::CellWalk(const openvdb::Vec3d& origin, const openvdb::Vec3d& dir,
                         const openvdb::Vec3d& invDir, double t0, double t1)
    : mT(t0), mT1(t1), mSteps(0) {
    constexpr double size = double(1 << Log2);
    const openvdb::Vec3d p = origin + t0 * dir;
    // Enter slightly inside so a start exactly on a face picks the cell the ray goes into.
    const double nudge = 1e-9 * std::max(1.0, (t1 - t0));
    const openvdb::Vec3d q = origin + std::min(t0 + nudge, 0.5 * (t0 + t1)) * dir;
    long total = 0;
    for (int a = 0; a < 3; ++a) {
        const double cf = std::floor(q[a] / size);
        mCell[a] = int(cf);
        if (dir[a] > 0.0) {
            mStep[a] = 1;
            mDelta[a] = size * invDir[a];
            mNext[a] = t0 + ((cf + 1.0) * size - p[a]) * invDir[a];
        } else if (dir[a] < 0.0) {
            mStep[a] = -1;
            mDelta[a] = -size * invDir[a];
            mNext[a] = t0 + (cf * size - p[a]) * invDir[a];
        } else {
            mStep[a] = 0;
            mDelta[a] = Inf;
            mNext[a] = Inf;
        }
        const double pEnd = (origin + t1 * dir)[a];
        total += long(std::abs(std::floor(pEnd / size) - cf)) + 1;
    }
    mSteps = int(std::min<long>(total + 3, std::numeric_limits<int>::max()));
}

template <int Log2> void CellWalk<Log2>::step() {
    const int a =
        mNext[0] < mNext[1] ? (mNext[0] < mNext[2] ? 0 : 2) : (mNext[1] < mNext[2] ? 1 : 2);
    mT = std::max(mT, mNext[a]);
    mCell[a] += mStep[a];
    mNext[a] += mDelta[a];
    if (--mSteps < 0 || !std::isfinite(mT))
        mT = mT1;
}

} // namespace

} // namespace scanvdb::render
