/// @file NoiseEstimate.cpp
/// @brief The median-absolute-fourth-difference noise estimate.

#include <scanvdb/volume/NoiseEstimate.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace scanvdb::volume {

namespace {

/// Whether the leaf at @a origin is read: about one in @a stride, chosen by a hash of its
/// distance, in leaves, from the nearer end of @a origins (the box of all leaf origins) along
/// each axis. A scan stored mirrored along an axis has its leaves mirrored onto leaves (when
/// that axis spans whole leaves), so it reads the same leaves and the same estimate; a choice
/// by the order of the walk read different ones, and an integer scan's median moved by a step.
bool chosenLeaf(const openvdb::Coord& origin, const openvdb::CoordBBox& origins,
                std::uint64_t stride) {
    std::uint64_t h = 0;
    for (int a = 0; a < 3; ++a) {
        const std::int64_t fromLow = std::int64_t(origin[a]) - origins.min()[a];
        const std::int64_t fromHigh = std::int64_t(origins.max()[a]) - origin[a];
        h = h * 0x100000001b3ull + std::uint64_t(std::min(fromLow, fromHigh));
    }
    // splitmix64's finaliser, so that neighbouring leaves scatter.
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    h ^= h >> 31;
    return h % stride == 0;
}

} // namespace

double estimateNoise(const openvdb::FloatGrid& grid) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    constexpr int Dim = int(Leaf::DIM);
    constexpr std::size_t MaxRuns = 1u << 18;
    // Runs per leaf: three axes, (Dim - 4) positions along each, Dim^2 lines.
    constexpr std::size_t RunsPerLeaf = 3 * (Dim - 4) * Dim * Dim;
    const std::size_t leaves = grid.tree().leafCount();
    const std::size_t stride = std::max<std::size_t>(1, leaves * RunsPerLeaf / MaxRuns);
    // One list of absolute fourth differences per index axis.
    std::vector<float> d[3];
    for (auto& axisD : d)
        axisD.reserve(std::min(leaves / stride + 1, MaxRuns / RunsPerLeaf + 1) * RunsPerLeaf / 3);
    openvdb::CoordBBox origins;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
        origins.expand(leaf->origin());
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        if (!chosenLeaf(leaf->origin(), origins, stride))
            continue;
        const float* v = leaf->buffer().data();
        const auto& on = leaf->getValueMask();
        for (int axis = 0; axis < 3; ++axis) {
            const int step = axis == 0 ? Dim * Dim : axis == 1 ? Dim : 1;
            for (int a = 0; a < Dim; ++a)
                for (int b = 0; b < Dim; ++b) {
                    // The line's first voxel: the axis coordinate 0, the other two (a, b).
                    const int base = axis == 0   ? a * Dim + b
                                     : axis == 1 ? a * Dim * Dim + b
                                                 : (a * Dim + b) * Dim;
                    for (int i = 2; i < Dim - 2; ++i) {
                        const int c = base + i * step;
                        bool active = true, flat = true;
                        for (int k = -2; k <= 2; ++k) {
                            active = active && on.isOn(openvdb::Index(c + k * step));
                            flat = flat && v[c + k * step] == v[c];
                        }
                        if (!active || flat)
                            continue;
                        const double f = double(v[c - 2 * step]) - 4.0 * v[c - step] + 6.0 * v[c] -
                                         4.0 * v[c + step] + double(v[c + 2 * step]);
                        d[axis].push_back(float(std::abs(f)));
                    }
                }
        }
    }
    // White noise reads the same along every axis; a signal that a fourth difference sees
    // (one near the sampling limit) rarely varies that fast along all three, so the smoothest
    // axis bounds the noise.
    // An axis with few runs (a grid one leaf thin, say) would give a ragged median: it takes
    // part only with a quarter of the most runs any axis has.
    const std::size_t most = std::max({d[0].size(), d[1].size(), d[2].size()});
    double least = -1.0;
    for (auto& axisD : d) {
        if (axisD.empty() || axisD.size() * 4 < most)
            continue;
        auto mid = axisD.begin() + std::ptrdiff_t(axisD.size() / 2);
        std::nth_element(axisD.begin(), mid, axisD.end());
        least = least < 0.0 ? double(*mid) : std::min(least, double(*mid));
    }
    return least < 0.0 ? 0.0 : least / (0.6744897501960817 * std::sqrt(70.0));
}

} // namespace scanvdb::volume
