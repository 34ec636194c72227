#include <scanvdb/volume/ColorGrid.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/Prune.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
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

/// Slice @a z of @a rgb into @a out (three planes of @a Sample: floats, or bytes for an 8-bit
/// scan, a quarter of the memory).
template <typename Sample> void readSlice(io::VolumeSource& rgb, int z, std::vector<Sample>& out) {
    out.resize(3 * rgb.info().sliceVoxels());
    if constexpr (std::is_same_v<Sample, float>)
        rgb.readSlices(z, 1, out.data());
    else
        rgb.readByteSlices(z, 1, out.data());
}

/// Sets the colour of every active voxel of slice @a z in @a leaves (the leaves of the layer
/// that holds it) from @a slice, that slice's three planes.
template <typename Sample>
void fillPlane(const io::VolumeInfo& info, int z, const Sample* slice,
               const std::vector<Vec3Leaf*>& leaves, std::size_t from, std::size_t to,
               const std::vector<float>& table, const ValueMapping& mapping, bool srgb) {
    constexpr int kDim = int(Vec3Leaf::DIM);
    const std::size_t n = info.sliceVoxels();
    for (std::size_t l = from; l < to; ++l) {
        Vec3Leaf& leaf = *leaves[l];
        const openvdb::Coord o = leaf.origin();
        const int lz = z - o.z();
        for (int x = std::max(0, -o.x()); x < kDim && o.x() + x < info.nx; ++x) {
            for (int y = std::max(0, -o.y()); y < kDim && o.y() + y < info.ny; ++y) {
                const openvdb::Index offset = Vec3Leaf::coordToOffset(openvdb::Coord(x, y, lz));
                if (!leaf.isValueOn(offset))
                    continue;
                const std::size_t p =
                    std::size_t(o.y() + y) * std::size_t(info.nx) + std::size_t(o.x() + x);
                openvdb::Vec3s colour;
                for (int c = 0; c < 3; ++c)
                    colour[c] =
                        component(float(slice[p + std::size_t(c) * n]), table, mapping, srgb);
                leaf.setValueOnly(offset, colour);
            }
        }
    }
}

/// Fills the leaves of each 8-slice layer of @a layers one slice at a time: a slice is read
/// into a buffer of its thread and sets its plane of every leaf of the layer, so that no more
/// than one slice per thread is held, whatever the scan's depth of leaves.
template <typename Sample>
void fillLayers(io::VolumeSource& rgb, const std::map<int, std::vector<Vec3Leaf*>>& layers,
                const std::vector<float>& table, const ValueMapping& mapping, bool srgb) {
    const io::VolumeInfo& info = rgb.info();
    constexpr int kLayer = int(Vec3Leaf::DIM);
    tbb::enumerable_thread_specific<std::vector<Sample>> slices;
    for (const auto& layer : layers) {
        // Named copies, not structured bindings: lambdas capture them (C++17).
        const int z0 = layer.first;
        const auto& leaves = layer.second;
        if (z0 < 0 || z0 >= info.nz)
            continue; // active voxels come from the slices only
        const int z1 = std::min(z0 + kLayer, info.nz);
        if (rgb.concurrentSlices()) {
            // One file per slice: the slices decode in parallel, each filling its own plane.
            tbb::parallel_for(z0, z1, [&](int z) {
                std::vector<Sample>& slice = slices.local();
                readSlice(rgb, z, slice);
                fillPlane(info, z, slice.data(), leaves, 0, leaves.size(), table, mapping, srgb);
            });
        } else {
            std::vector<Sample>& slice = slices.local();
            for (int z = z0; z < z1; ++z) {
                readSlice(rgb, z, slice);
                tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size()),
                                  [&](const tbb::blocked_range<std::size_t>& r) {
                                      fillPlane(info, z, slice.data(), leaves, r.begin(), r.end(),
                                                table, mapping, srgb);
                                  });
            }
        }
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

bool mapsToSrgb(io::SampleType type, const ValueMapping& mapping) {
    const ValueMapping d = defaultMapping(type);
    return io::isIntegerType(type) && mapping.scale == d.scale && mapping.offset == d.offset;
}

Vec3SGrid::Ptr buildScanColorGrid(const openvdb::FloatGrid& density, const io::SourceOptions& scan,
                                  const ValueMapping& mapping) {
    io::SourceOptions colour = scan;
    colour.channel = io::ChannelChoice::Rgb;
    const std::unique_ptr<io::VolumeSource> rgb = io::openSource(colour);
    return buildColorGrid(density, *rgb, mapping, mapsToSrgb(rgb->info().type, mapping));
}

} // namespace scanvdb::volume
