#include <scanvdb/volume/ColorGrid.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/Prune.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace scanvdb::volume {

using openvdb::Vec3SGrid;
using Vec3Leaf = openvdb::Vec3STree::LeafNodeType;

float srgbDecode(float v) {
    if (!(v > 0.f))
        return 0.f;
    return v <= 0.04045f ? v / 12.92f : float(std::pow((double(v) + 0.055) / 1.055, 2.4));
}

namespace {

/// A stored sample value to its colour component: @a table's entry for the whole numbers it
/// holds (every sample of an 8-bit scan), else mapped by @a mapping and decoded when @a srgb.
float component(float stored, const std::vector<float>& table, const ValueMapping& mapping,
                bool srgb) {
    if (stored >= 0.f && stored < float(table.size()) && stored == std::floor(stored))
        return table[std::size_t(stored)];
    const float c = float(double(stored) * mapping.scale + mapping.offset);
    return srgb ? srgbDecode(c) : c;
}

/// Fills the leaves of each 8-slice layer of @a layers from one read of its slices, held as
/// @a Sample (floats; bytes for an 8-bit scan, a quarter of the memory, each slice read as
/// floats into a scratch of its thread first, since that is what readSlices() delivers).
template <typename Sample>
void fillLayers(io::VolumeSource& rgb, const std::map<int, std::vector<Vec3Leaf*>>& layers,
                const std::vector<float>& table, const ValueMapping& mapping, bool srgb) {
    const io::VolumeInfo& info = rgb.info();
    const std::size_t n = info.sliceVoxels();
    constexpr int kLayer = int(Vec3Leaf::DIM);
    constexpr bool kFloat = std::is_same_v<Sample, float>;
    // One layer's slices, each three planes (R, G, B).
    std::vector<Sample> slab;
    tbb::enumerable_thread_specific<std::vector<float>> scratch;
    auto readSlice = [&](int z0, int z) {
        Sample* out = slab.data() + 3 * n * std::size_t(z - z0);
        if constexpr (kFloat) {
            rgb.readSlices(z, 1, out);
        } else {
            std::vector<float>& floats = scratch.local();
            floats.resize(3 * n);
            rgb.readSlices(z, 1, floats.data());
            for (std::size_t q = 0; q < 3 * n; ++q)
                out[q] = Sample(floats[q]); // 0-255, whole numbers
        }
    };
    for (const auto& layer : layers) {
        // Named copies, not structured bindings: lambdas capture them (C++17).
        const int z0 = layer.first;
        const auto& leaves = layer.second;
        if (z0 < 0 || z0 >= info.nz)
            continue; // active voxels come from the slices only
        const int count = std::min(kLayer, info.nz - z0);
        slab.resize(3 * n * std::size_t(count));
        if (rgb.concurrentSlices()) {
            // One file per slice: the slices decode in parallel.
            tbb::parallel_for(z0, z0 + count, [&](int z) { readSlice(z0, z); });
        } else {
            for (int z = z0; z < z0 + count; ++z)
                readSlice(z0, z);
        }
        tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t l) {
            Vec3Leaf& leaf = *leaves[l];
            for (auto it = leaf.beginValueOn(); it; ++it) {
                const openvdb::Coord ijk = it.getCoord();
                if (ijk.x() < 0 || ijk.y() < 0 || ijk.x() >= info.nx || ijk.y() >= info.ny ||
                    ijk.z() >= z0 + count)
                    continue;
                const std::size_t p = 3 * n * std::size_t(ijk.z() - z0) +
                                      std::size_t(ijk.y()) * std::size_t(info.nx) +
                                      std::size_t(ijk.x());
                openvdb::Vec3s colour;
                for (int c = 0; c < 3; ++c)
                    colour[c] =
                        component(float(slab[p + std::size_t(c) * n]), table, mapping, srgb);
                it.setValue(colour);
            }
        });
    }
}

} // namespace

Vec3SGrid::Ptr buildColorGrid(const openvdb::FloatGrid& density, io::VolumeSource& rgb,
                              const ValueMapping& mapping, bool srgb) {
    const io::VolumeInfo& info = rgb.info();
    if (info.channels != 3)
        throw Error(rgb.path(), "was not opened for its colour: it delivers " +
                                    std::to_string(info.channels) + " channel(s), not R, G, B");
    auto grid = Vec3SGrid::create(openvdb::Vec3s(0.f));
    grid->setName("color");
    grid->setTransform(density.constTransformPtr()->copy());
    openvdb::Vec3STree& tree = grid->tree();
    tree.topologyUnion(density.tree());
    tree.voxelizeActiveTiles(); // every active voxel gets a colour of its own

    // Leaves by the 8-slice layer they lie in.
    std::map<int, std::vector<Vec3Leaf*>> layers;
    for (auto leaf = tree.beginLeaf(); leaf; ++leaf)
        layers[leaf->origin().z()].push_back(&*leaf);
    // The colour of each 8-bit sample, computed once (the same arithmetic as for any sample).
    std::vector<float> table(info.type == io::SampleType::UInt8 ? 256 : 0);
    for (std::size_t s = 0; s < table.size(); ++s) {
        table[s] = float(double(float(s)) * mapping.scale + mapping.offset);
        if (srgb)
            table[s] = srgbDecode(table[s]);
    }
    if (info.type == io::SampleType::UInt8)
        fillLayers<std::uint8_t>(rgb, layers, table, mapping, srgb);
    else
        fillLayers<float>(rgb, layers, table, mapping, srgb);
    return grid;
}

} // namespace scanvdb::volume
