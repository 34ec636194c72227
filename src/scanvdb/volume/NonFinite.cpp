#include <scanvdb/volume/NonFinite.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_reduce.h>

#include <cmath>

namespace scanvdb::volume {

namespace {

/// 0 finite, 1 NaN, 2 infinite (a vector: its first non-finite component decides).
template <typename T> int classify(const T& v) {
    if constexpr (std::is_floating_point_v<T>) {
        return std::isnan(v) ? 1 : std::isinf(v) ? 2 : 0;
    } else {
        for (int i = 0; i < 3; ++i)
            if (int c = classify(v[i]))
                return c;
        return 0;
    }
}

void note(NonFiniteReport& r, int kind, const openvdb::Coord& xyz) {
    if (kind == 0)
        return;
    if (r.count() == 0 || xyz < r.first)
        r.first = xyz;
    (kind == 1 ? r.nan : r.inf) += 1;
}

void merge(NonFiniteReport& into, const NonFiniteReport& from) {
    if (from.count() == 0)
        return;
    if (into.count() == 0 || from.first < into.first)
        into.first = from.first;
    into.nan += from.nan;
    into.inf += from.inf;
}

template <typename GridT> bool scan(const openvdb::GridBase& base, NonFiniteReport& report) {
    const auto* grid = dynamic_cast<const GridT*>(&base);
    if (!grid)
        return false;
    using TreeT = typename GridT::TreeType;
    const TreeT& tree = grid->tree();
    report.background = classify(tree.background()) != 0;
    // Tiles (active or not), above the leaves.
    auto tiles = tree.cbeginValueAll();
    tiles.setMaxDepth(TreeT::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles)
        note(report, classify(*tiles), tiles.getCoord());
    // Every voxel of every leaf.
    openvdb::tree::LeafManager<const TreeT> leaves(tree);
    using Range = typename openvdb::tree::LeafManager<const TreeT>::LeafRange;
    const NonFiniteReport voxels = tbb::parallel_reduce(
        leaves.leafRange(), NonFiniteReport{},
        [](const Range& range, NonFiniteReport r) {
            for (auto leaf = range.begin(); leaf; ++leaf) {
                const auto* data = leaf->buffer().data();
                for (openvdb::Index i = 0; i < TreeT::LeafNodeType::SIZE; ++i)
                    if (int kind = classify(data[i]))
                        note(r, kind, leaf->offsetToGlobalCoord(i));
            }
            return r;
        },
        [](NonFiniteReport a, const NonFiniteReport& b) {
            merge(a, b);
            return a;
        });
    merge(report, voxels);
    return true;
}

} // namespace

NonFiniteReport findNonFinite(const openvdb::GridBase& grid) {
    NonFiniteReport r;
    scan<openvdb::FloatGrid>(grid, r) || scan<openvdb::DoubleGrid>(grid, r) ||
        scan<openvdb::Vec3SGrid>(grid, r) || scan<openvdb::Vec3DGrid>(grid, r);
    return r;
}

std::string describeNonFinite(const NonFiniteReport& r, const std::string& gridName) {
    std::string s = "grid '" + gridName + "' holds ";
    if (r.count() > 0) {
        if (r.nan)
            s += std::to_string(r.nan) + " NaN";
        if (r.nan && r.inf)
            s += " and ";
        if (r.inf)
            s += std::to_string(r.inf) + " infinite";
        s += r.count() == 1 ? " value" : " values";
        s += ", the first at voxel (" + std::to_string(r.first.x()) + ", " +
             std::to_string(r.first.y()) + ", " + std::to_string(r.first.z()) + ")";
        if (r.background)
            s += ", and";
    }
    if (r.background)
        s += " a non-finite background value";
    return s;
}

void requireFinite(const openvdb::GridBase& grid, const std::string& file) {
    const NonFiniteReport r = findNonFinite(grid);
    if (r.count() == 0 && !r.background)
        return;
    throw Error(file, describeNonFinite(r, grid.getName()) +
                          ": scanvdb renders finite values only (replace them in the source)");
}

} // namespace scanvdb::volume
