/// @file NoiseEstimate.cpp
/// @brief The median-absolute-fourth-difference noise estimate.

#include <scanvdb/volume/NoiseEstimate.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace scanvdb::volume {

double estimateNoise(const openvdb::FloatGrid& grid) {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    constexpr int Dim = int(Leaf::DIM);
    constexpr std::size_t MaxRuns = 1u << 18;
    // Runs per leaf: three axes, (Dim - 4) positions along each, Dim^2 lines.
    constexpr std::size_t RunsPerLeaf = 3 * (Dim - 4) * Dim * Dim;
    const std::size_t leaves = grid.tree().leafCount();
    const std::size_t stride = std::max<std::size_t>(1, leaves * RunsPerLeaf / MaxRuns);
    std::vector<float> d;
    d.reserve(std::min(leaves / stride + 1, MaxRuns / RunsPerLeaf + 1) * RunsPerLeaf);
    std::size_t n = 0;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf, ++n) {
        if (n % stride != 0)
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
                        d.push_back(float(std::abs(f)));
                    }
                }
        }
    }
    if (d.empty())
        return 0.0;
    auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    return double(*mid) / (0.6744897501960817 * std::sqrt(70.0));
}

} // namespace scanvdb::volume
