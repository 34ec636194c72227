/// @file ValueRange.cpp
/// @brief One pass over every value of a float grid, and the metadata that records its result.

#include <scanvdb/volume/ValueRange.h>

#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

namespace scanvdb::volume {

const char* const kValueRangeMetaName = "scanvdb_value_range";

namespace {

/// Widens @a s by @a v (a non-finite @a v only clears finite).
void add(ValueScan& s, float v) {
    if (!std::isfinite(v)) {
        s.finite = false;
        return;
    }
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
}

ValueScan join(ValueScan a, const ValueScan& b) {
    a.min = std::min(a.min, b.min);
    a.max = std::max(a.max, b.max);
    a.finite = a.finite && b.finite;
    return a;
}

} // namespace

ValueScan scanValues(const openvdb::FloatGrid& grid) {
    const openvdb::FloatTree& tree = grid.tree();
    // Seeded with the background, or with an empty range when even that is not finite.
    const float background = grid.background();
    ValueScan start;
    if (std::isfinite(background)) {
        start.min = start.max = background;
    } else {
        start.min = std::numeric_limits<float>::infinity();
        start.max = -std::numeric_limits<float>::infinity();
        start.finite = false;
    }
    ValueScan all = start;
    auto tile = tree.cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile)
        add(all, *tile);
    using Leaves = openvdb::tree::LeafManager<const openvdb::FloatTree>;
    Leaves leaves(tree);
    const ValueScan voxels = tbb::parallel_reduce(
        leaves.leafRange(), start,
        [](const Leaves::LeafRange& range, ValueScan s) {
            for (auto leaf = range.begin(); leaf; ++leaf) {
                const float* data = leaf->buffer().data();
                for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i)
                    add(s, data[i]);
            }
            return s;
        },
        join);
    return join(all, voxels);
}

void stampValueRange(openvdb::GridBase& grid) {
    grid.removeMeta(kValueRangeMetaName);
    const auto* floats = dynamic_cast<const openvdb::FloatGrid*>(&grid);
    if (!floats || grid.saveFloatAsHalf())
        return;
    const ValueScan s = scanValues(*floats);
    if (s.finite)
        grid.insertMeta(kValueRangeMetaName, openvdb::Vec2SMetadata(openvdb::Vec2s(s.min, s.max)));
}

std::optional<ValueRange> recordedValueRange(const openvdb::GridBase& grid) {
    const auto meta = grid.getMetadata<openvdb::Vec2SMetadata>(kValueRangeMetaName);
    if (!meta)
        return std::nullopt;
    const openvdb::Vec2s v = meta->value();
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !(v[0] <= v[1]))
        return std::nullopt;
    return ValueRange{v[0], v[1]};
}

} // namespace scanvdb::volume
