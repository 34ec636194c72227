#include <scanvdb/volume/Slab.h>
#include <scanvdb/volume/ValueRange.h>

#include <scanvdb/core/Error.h>

#include <algorithm>
#include <map>

namespace scanvdb::volume {

namespace {

constexpr int kLayer = int(openvdb::FloatTree::LeafNodeType::DIM);

const char* const kSlabKeys[] = {"slab_index",      "slab_count",       "slab_z_begin",
                                 "slab_z_end",      "slab_volume_dims", "slab_sample_min",
                                 "slab_sample_max", "slab_half"};

bool isSlabKey(const std::string& key) {
    return std::find(std::begin(kSlabKeys), std::end(kSlabKeys), key) != std::end(kSlabKeys);
}

/// Keys a part's own make-up decides, not the conversion: the slab's, and the statistics the
/// writers record per grid (OpenVDB's file_bbox_min, ..., scanvdb's value range), which they
/// write afresh.
bool isPartKey(const std::string& key) {
    return isSlabKey(key) || key.rfind("file_", 0) == 0 || key == kValueRangeMetaName;
}

std::string slicesText(const SliceRange& r) {
    return "slices " + std::to_string(r.begin) + "-" + std::to_string(r.end - 1);
}

/// What one part says about itself.
struct PartInfo {
    const SlabPart* part = nullptr;
    SlabSpec slab;
    SliceRange slices;
    openvdb::Vec3i dims{0, 0, 0};
    int nz = 0;
    float min = 0.f, max = 0.f;
    bool half = false;
};

template <typename MetaT> auto required(const SlabPart& p, const std::string& key) {
    const auto meta = p.grid->getMetadata<MetaT>(key);
    if (!meta)
        throw Error(p.path, "is not a slab of a split conversion (grid '" + p.grid->getName() +
                                "' has no '" + key + "')");
    return meta->value();
}

PartInfo readPart(const SlabPart& p) {
    PartInfo info;
    info.part = &p;
    info.slab.index = required<openvdb::Int32Metadata>(p, "slab_index");
    info.slab.count = required<openvdb::Int32Metadata>(p, "slab_count");
    info.slices.begin = required<openvdb::Int32Metadata>(p, "slab_z_begin");
    info.slices.end = required<openvdb::Int32Metadata>(p, "slab_z_end");
    info.min = required<openvdb::FloatMetadata>(p, "slab_sample_min");
    info.max = required<openvdb::FloatMetadata>(p, "slab_sample_max");
    info.half = required<openvdb::BoolMetadata>(p, "slab_half");
    info.dims = required<openvdb::Vec3IMetadata>(p, "slab_volume_dims");
    info.nz = info.dims.z();
    return info;
}

/// Throws unless @a b was made by the same conversion as @a a (all but the slab's own keys).
void requireSameConversion(const PartInfo& a, const PartInfo& b) {
    const openvdb::FloatGrid& ga = *a.part->grid;
    const openvdb::FloatGrid& gb = *b.part->grid;
    const std::string& path = b.part->path;
    const std::string other = " than " + a.part->path + ": not slabs of one conversion";
    if (b.slab.count != a.slab.count)
        throw Error(path, "is slab " + std::to_string(b.slab.index) + " of " +
                              std::to_string(b.slab.count) + ", but " + a.part->path +
                              " is of a split into " + std::to_string(a.slab.count));
    if (b.dims != a.dims)
        throw Error(path, "is a slab of a volume of " + std::to_string(b.dims.x()) + "x" +
                              std::to_string(b.dims.y()) + "x" + std::to_string(b.dims.z()) +
                              ", another" + other);
    if (gb.getName() != ga.getName())
        throw Error(path, "holds grid '" + gb.getName() + "', another" + other);
    if (gb.getGridClass() != ga.getGridClass() || gb.background() != ga.background())
        throw Error(path, "holds another kind of grid" + other);
    if (*gb.constTransformPtr() != *ga.constTransformPtr())
        throw Error(path, "has another transform" + other);
    for (auto it = gb.beginMeta(); it != gb.endMeta(); ++it) {
        if (isPartKey(it->first))
            continue;
        const auto mine = ga[it->first];
        if (!mine || mine->str() != it->second->str() || mine->typeName() != it->second->typeName())
            throw Error(path,
                        "has another '" + it->first + "' (" + it->second->str() + ")" + other);
    }
    for (auto it = ga.beginMeta(); it != ga.endMeta(); ++it)
        if (!isPartKey(it->first) && !gb[it->first])
            throw Error(path, "has no '" + it->first + "'" + other);
}

/// Adds a copy of every leaf and every tile that is not background of @a from to @a to.
void copyNodes(const openvdb::FloatTree& from, openvdb::FloatTree& to) {
    using LeafT = openvdb::FloatTree::LeafNodeType;
    for (auto leaf = from.cbeginLeaf(); leaf; ++leaf)
        to.addLeaf(new LeafT(*leaf));
    auto tile = from.cbeginValueAll();
    tile.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
        if (!tile.isTileValue() || (!tile.isValueOn() && *tile == from.background()))
            continue;
        to.addTile(tile.getLevel(), tile.getCoord(), *tile, tile.isValueOn());
    }
}

} // namespace

SliceRange slabSlices(const SlabSpec& slab, int nz) {
    const int layers = (nz + kLayer - 1) / kLayer;
    if (slab.count < 1 || slab.index < 0 || slab.index >= slab.count)
        throw ParameterError("slab", "slab " + std::to_string(slab.index) + " of " +
                                         std::to_string(slab.count) +
                                         " does not exist (slabs are numbered from 0)");
    if (slab.count > layers)
        throw ParameterError("slab", "a split into " + std::to_string(slab.count) +
                                         " slabs is finer than the " + std::to_string(layers) +
                                         " layers of 8 slices of the " + std::to_string(nz) +
                                         " slices");
    const auto layerStart = [&](int k) { return int(std::int64_t(k) * layers / slab.count); };
    return {layerStart(slab.index) * kLayer, std::min(nz, layerStart(slab.index + 1) * kLayer)};
}

void stampSlabMetadata(openvdb::GridBase& grid, const SlabSpec& slab, const SliceRange& slices,
                       const openvdb::Vec3i& volumeDims, const BuildReport& report, bool saveHalf) {
    grid.insertMeta("slab_volume_dims", openvdb::Vec3IMetadata(volumeDims));
    grid.insertMeta("slab_index", openvdb::Int32Metadata(slab.index));
    grid.insertMeta("slab_count", openvdb::Int32Metadata(slab.count));
    grid.insertMeta("slab_z_begin", openvdb::Int32Metadata(slices.begin));
    grid.insertMeta("slab_z_end", openvdb::Int32Metadata(slices.end));
    grid.insertMeta("slab_sample_min", openvdb::FloatMetadata(report.minValue));
    grid.insertMeta("slab_sample_max", openvdb::FloatMetadata(report.maxValue));
    grid.insertMeta("slab_half", openvdb::BoolMetadata(saveHalf));
}

openvdb::FloatGrid::Ptr mergeSlabs(const std::vector<SlabPart>& parts) {
    if (parts.empty())
        throw Error("", "no slabs to merge");
    std::vector<PartInfo> infos;
    for (const SlabPart& p : parts)
        infos.push_back(readPart(p));
    std::map<int, const PartInfo*> byIndex;
    for (const PartInfo& info : infos) {
        requireSameConversion(infos.front(), info);
        const std::string& path = info.part->path;
        const SliceRange expected = slabSlices(info.slab, info.nz);
        if (info.slices.begin != expected.begin || info.slices.end != expected.end)
            throw Error(path, "claims " + slicesText(info.slices) + ", but slab " +
                                  std::to_string(info.slab.index) + " of " +
                                  std::to_string(info.slab.count) + " holds " +
                                  slicesText(expected) + " (overlapping slabs)");
        const auto [it, fresh] = byIndex.emplace(info.slab.index, &info);
        if (!fresh)
            throw Error(path, "is slab " + std::to_string(info.slab.index) + " again (" +
                                  it->second->part->path + " is too)");
    }
    const PartInfo& first = infos.front();
    for (int k = 0; k < first.slab.count; ++k) {
        if (byIndex.count(k))
            continue;
        const SliceRange hole = slabSlices({k, first.slab.count}, first.nz);
        throw Error(first.part->path, "slab " + std::to_string(k) + " of " +
                                          std::to_string(first.slab.count) + " (" +
                                          slicesText(hole) + ") is missing: a hole");
    }

    auto tree = std::make_shared<openvdb::FloatTree>(0.f);
    float dataMin = std::numeric_limits<float>::infinity(), dataMax = -dataMin;
    for (const auto& [k, info] : byIndex) {
        copyNodes(info->part->grid->tree(), *tree);
        dataMin = std::min(dataMin, info->min);
        dataMax = std::max(dataMax, info->max);
    }
    finishTree(*tree, dataMin, dataMax);

    const openvdb::FloatGrid& model = *first.part->grid;
    auto grid = openvdb::FloatGrid::create(tree);
    grid->setTransform(model.constTransformPtr()->copy());
    for (auto it = model.beginMeta(); it != model.endMeta(); ++it)
        if (!isPartKey(it->first))
            grid->insertMeta(it->first, *it->second);
    grid->setName(model.getName());
    grid->setGridClass(model.getGridClass());
    grid->setSaveFloatAsHalf(first.half);
    return grid;
}

} // namespace scanvdb::volume
