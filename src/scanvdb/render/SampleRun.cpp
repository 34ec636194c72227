/// @file SampleRun.cpp
/// @brief The run of trilinear samples in one block, once per instruction set (Highway's
/// foreach_target re-includes this file for each), dispatched to the best one at run time.
///
/// Built with -ffp-contract=off (CMakeLists.txt): a compiler may otherwise fuse a multiply
/// and an add of the AVX2 and AVX-512 versions into one rounding, and the samples would
/// differ from the scalar sampler's in their last bit.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "scanvdb/render/SampleRun.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include "scanvdb/render/SampleRun.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace scanvdb::render {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// The steps from @a first in the block, and with @a kSample their samples into @a out.
template <bool kSample>
HWY_INLINE int RunImpl(const RunBlock& block, const RaySteps& s, int first, int end, float* out) {
    const hn::ScalableTag<double> dd;
    const hn::Rebind<int32_t, decltype(dd)> di;
    const hn::Rebind<float, decltype(dd)> df;
    const hn::Rebind<uint32_t, decltype(dd)> du32;
    const hn::Rebind<uint64_t, decltype(dd)> du64;
    const hn::Rebind<int64_t, decltype(dd)> di64;
    const int lanes = int(hn::Lanes(dd));

    const auto half = hn::Set(dd, 0.5), dt = hn::Set(dd, s.dt), t0 = hn::Set(dd, s.t0);
    const auto ox = hn::Set(dd, s.origin[0]), oy = hn::Set(dd, s.origin[1]),
               oz = hn::Set(dd, s.origin[2]);
    const auto dx = hn::Set(dd, s.dir[0]), dy = hn::Set(dd, s.dir[1]), dz = hn::Set(dd, s.dir[2]);
    const auto high = hn::Set(di, ~7), low = hn::Set(di, 7);
    const auto bx = hn::Set(di, block.origin[0]), by = hn::Set(di, block.origin[1]),
               bz = hn::Set(di, block.origin[2]);
    // The brick is 9^3 with x slowest: a cell's corners lie at these offsets from its first.
    constexpr int N = 9;
    const int corner[8] = {0, 1, N, N + 1, N * N, N * N + 1, N * N + N, N * N + N + 1};

    // Iota once: built per chunk it went through the stack, and its load waited on the stores.
    const auto lane = hn::Iota(di, 0);
    HWY_ALIGN float tail[HWY_MAX_BYTES / sizeof(float)];
    int k = first;
    while (k < end) {
        // As LinearSampler::stepPoint() computes it: t0 + (k + 0.5) * dt, then origin + dir * t.
        const auto t = hn::Add(
            t0, hn::Mul(hn::Add(hn::PromoteTo(dd, hn::Add(lane, hn::Set(di, k))), half), dt));
        const auto px = hn::Add(ox, hn::Mul(dx, t)), py = hn::Add(oy, hn::Mul(dy, t)),
                   pz = hn::Add(oz, hn::Mul(dz, t));
        const auto fx = hn::Floor(px), fy = hn::Floor(py), fz = hn::Floor(pz);
        const auto cx = hn::DemoteTo(di, fx), cy = hn::DemoteTo(di, fy), cz = hn::DemoteTo(di, fz);
        const auto inBlock =
            hn::And(hn::And(hn::Eq(hn::And(cx, high), bx), hn::Eq(hn::And(cy, high), by)),
                    hn::Eq(hn::And(cz, high), bz));
        const intptr_t firstOut = hn::FindFirstTrue(di, hn::Not(inBlock));
        const int take = std::min(firstOut < 0 ? lanes : int(firstOut), end - k);
        if (take == 0)
            break;

        if constexpr (kSample) {
            auto v = hn::Set(df, block.value);
            if (block.brick) {
                const auto ux = hn::Sub(px, fx), uy = hn::Sub(py, fy), uz = hn::Sub(pz, fz);
                const auto cell = hn::Add(hn::Add(hn::Mul(hn::And(cx, low), hn::Set(di, N * N)),
                                                  hn::Mul(hn::And(cy, low), hn::Set(di, N))),
                                          hn::And(cz, low));
                // The corners come in pairs along z, side by side in memory: one 64-bit gather
                // reads two, half the gathers of one per corner.
                const auto bytes = hn::ShiftLeft<2>(hn::PromoteTo(di64, cell));
                const auto* base = reinterpret_cast<const uint64_t*>(block.brick);
                decltype(v) b[8];
                for (int i = 0; i < 8; i += 2) {
                    const auto pair =
                        hn::GatherOffset(du64, base, hn::Add(bytes, hn::Set(di64, 4 * corner[i])));
                    b[i] = hn::BitCast(df, hn::TruncateTo(du32, pair));
                    b[i + 1] = hn::BitCast(df, hn::TruncateTo(du32, hn::ShiftRight<32>(pair)));
                }
                // kernels::trilinear(): the corner differences in float, the lerps in double.
                const auto lerpX = [&](const decltype(v)& a, const decltype(v)& c) {
                    return hn::Add(hn::PromoteTo(dd, a),
                                   hn::Mul(hn::PromoteTo(dd, hn::Sub(c, a)), ux));
                };
                const auto x00 = lerpX(b[0], b[4]), x01 = lerpX(b[1], b[5]);
                const auto x10 = lerpX(b[2], b[6]), x11 = lerpX(b[3], b[7]);
                const auto y0 = hn::Add(x00, hn::Mul(hn::Sub(x10, x00), uy));
                const auto y1 = hn::Add(x01, hn::Mul(hn::Sub(x11, x01), uy));
                v = hn::DemoteTo(df, hn::Add(y0, hn::Mul(hn::Sub(y1, y0), uz)));
            }
            if (take == lanes) {
                hn::StoreU(v, df, out + (k - first));
            } else {
                hn::Store(v, df, tail);
                std::copy(tail, tail + take, out + (k - first));
            }
        }
        k += take;
        if (take < lanes) // the next point lies in another block, or the run is done
            break;
    }
    return k - first;
}

int SampleRunImpl(const RunBlock& block, const RaySteps& s, int first, int end, float* out) {
    return RunImpl<true>(block, s, first, end, out);
}

int RunLengthImpl(const RunBlock& block, const RaySteps& s, int first, int end) {
    return RunImpl<false>(block, s, first, end, nullptr);
}

const char* SampleRunTargetImpl() {
    return hwy::TargetName(HWY_TARGET);
}

int SampleRunLanesImpl() {
    return int(hn::Lanes(hn::ScalableTag<double>()));
}

} // namespace HWY_NAMESPACE
} // namespace scanvdb::render
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace scanvdb::render {

HWY_EXPORT(SampleRunImpl);
HWY_EXPORT(RunLengthImpl);
HWY_EXPORT(SampleRunTargetImpl);
HWY_EXPORT(SampleRunLanesImpl);

int sampleRun(const RunBlock& block, const RaySteps& steps, int first, int end, float* out) {
    return HWY_DYNAMIC_DISPATCH(SampleRunImpl)(block, steps, first, end, out);
}

int runLength(const RunBlock& block, const RaySteps& steps, int first, int end) {
    return HWY_DYNAMIC_DISPATCH(RunLengthImpl)(block, steps, first, end);
}

const char* sampleRunTarget() {
    return HWY_DYNAMIC_DISPATCH(SampleRunTargetImpl)();
}

bool sampleRunPays() {
    return HWY_DYNAMIC_DISPATCH(SampleRunLanesImpl)() >= 4;
}

} // namespace scanvdb::render
#endif
