#include <scanvdb/volume/GridBuilder.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/Memory.h>
#include <scanvdb/io/Geometry.h>

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace scanvdb::volume {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;
using LeafT = FloatTree::LeafNodeType;

ValueMapping defaultMapping(io::SampleType type) {
    ValueMapping m;
    if (io::isIntegerType(type))
        m.scale = 1.0 / io::typeMaximum(type);
    return m;
}

float automaticLowerBound(io::SampleType type, bool defaultMapping) {
    return io::isIntegerType(type) && defaultMapping ? kAutomaticThreshold
                                                     : -std::numeric_limits<float>::infinity();
}

void checkIsoInBand(double iso, const BuildOptions& build, const std::string& parameter) {
    if (iso >= build.lower && iso <= build.upper)
        return;
    throw ParameterError(parameter,
                         "iso-value " + std::to_string(iso) + " lies outside the kept band [" +
                             std::to_string(build.lower) + ", " + std::to_string(build.upper) +
                             "] (widen it with the threshold or the iso range)");
}

namespace {
/// @a v in the fewest digits that say it (%g): for messages.
std::string text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return std::string(buf);
}
} // namespace

/// OpenVDB's scale maps require |det| >= 3 * Tolerance<double> (3e-15).
constexpr double kMinVoxelVolume = 3e-15;
/// The farthest origin, in voxel sizes, that OpenVDB's transform keeps exact enough.
constexpr double kMaxOriginVoxels = 1e15;

openvdb::math::Transform::Ptr makeTransform(const openvdb::Vec3d& spacing,
                                            const openvdb::Vec3d& origin) {
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(spacing[a]) || spacing[a] <= 0.0)
            throw ParameterError("spacing", "voxel spacing must be finite and positive, got " +
                                                text(spacing[a]));
        if (!std::isfinite(origin[a]))
            throw ParameterError("origin", "origin must be finite");
    }
    // OpenVDB refuses a scale whose determinant is below 3e-15 as singular.
    const double volume = spacing[0] * spacing[1] * spacing[2];
    if (volume < kMinVoxelVolume)
        throw ParameterError("spacing", "the voxel volume SX*SY*SZ is " + text(volume) +
                                            ", below OpenVDB's smallest, " + text(kMinVoxelVolume) +
                                            " (give the spacing in larger units, e.g. mm)");
    // Beyond about 2^53 voxel sizes from index 0, OpenVDB's transform (a double 4x4 matrix)
    // loses the voxel size and refuses the map; 1e15 keeps well inside.
    const double smallest = std::min({spacing[0], spacing[1], spacing[2]});
    for (int a = 0; a < 3; ++a) {
        if (std::abs(origin[a]) > kMaxOriginVoxels * smallest)
            throw ParameterError("origin", "|" + text(origin[a]) +
                                               "| is too far from 0: the "
                                               "origin must lie within " +
                                               text(kMaxOriginVoxels) + " voxel sizes (here " +
                                               text(kMaxOriginVoxels * smallest) + ")");
    }
    openvdb::math::MapBase::Ptr map;
    if (spacing[0] == spacing[1] && spacing[1] == spacing[2])
        map = std::make_shared<openvdb::math::UniformScaleTranslateMap>(spacing[0], origin);
    else
        map = std::make_shared<openvdb::math::ScaleTranslateMap>(spacing, origin);
    return std::make_shared<openvdb::math::Transform>(map);
}

openvdb::math::Transform::Ptr makeTransform(const io::Affine& m) {
    // The readers refuse such a map first, naming their file (io::affineProblem()).
    if (const std::string problem = io::affineProblem(m); !problem.empty())
        throw ParameterError("indexToWorld", "index-to-world map " + problem);
    const bool axisAligned = m[1] == 0.0 && m[2] == 0.0 && m[4] == 0.0 && m[6] == 0.0 &&
                             m[8] == 0.0 && m[9] == 0.0 && m[0] > 0.0 && m[5] > 0.0 && m[10] > 0.0;
    if (axisAligned)
        return makeTransform(openvdb::Vec3d(m[0], m[5], m[10]), openvdb::Vec3d(m[3], m[7], m[11]));
    // OpenVDB multiplies row vectors (world = index * M): the transpose of io::Affine.
    openvdb::Mat4d mat;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            mat(c, r) = m[std::size_t(r * 4 + c)];
    return std::make_shared<openvdb::math::Transform>(
        std::make_shared<openvdb::math::AffineMap>(mat));
}

namespace {

constexpr int kLeaf = int(LeafT::DIM); // 8

/// out(i,j) = op over the (2r+1)^2 box around (i,j), clipped to the slice. Separable, and
/// written as whole-row passes per offset so that the compiler vectorises them.
template <typename T, typename Op>
void boxReduce2D(const T* in, T* out, int nx, int ny, int r, Op op, std::vector<T>& tmp) {
    tmp.resize(std::size_t(nx) * ny);
    for (int j = 0; j < ny; ++j) {
        const T* row = in + std::size_t(j) * nx;
        T* t = tmp.data() + std::size_t(j) * nx;
        std::memcpy(t, row, sizeof(T) * nx);
        for (int d = 1; d <= r && d < nx; ++d) {
            for (int i = 0; i < nx - d; ++i)
                t[i] = op(t[i], row[i + d]);
            for (int i = d; i < nx; ++i)
                t[i] = op(t[i], row[i - d]);
        }
    }
    for (int j = 0; j < ny; ++j) {
        T* o = out + std::size_t(j) * nx;
        std::memcpy(o, tmp.data() + std::size_t(j) * nx, sizeof(T) * nx);
        for (int d = std::max(0, j - r); d <= std::min(ny - 1, j + r); ++d) {
            if (d == j)
                continue;
            const T* t = tmp.data() + std::size_t(d) * nx;
            for (int i = 0; i < nx; ++i)
                o[i] = op(o[i], t[i]);
        }
    }
}

/// Everything the pipeline derives from one slice. Buffers are recycled through a pool:
/// fresh multi-megabyte allocations per slice cost more in page faults than the work.
struct SliceData {
    /// The slice's values: its stored samples (1 or 2 bytes each, mapped through the
    /// pipeline's table when read) when every sample is an integer of the scan's 8- or 16-bit
    /// type, else the mapped values as floats (4 bytes each).
    std::vector<unsigned char> samples;
    int width = 4;
    /// Per voxel, bit 0: value <= upper, bit 1: value >= lower (the band test's inputs).
    std::vector<uint8_t> flags;
    std::vector<uint8_t> bandXY; ///< band test of this slice, dilated by the halo in x and y
    bool hasBand = false;
    float lo = 0.f, hi = 0.f;

    /// Values [p, p + count) of the slice.
    void values(std::size_t p, int count, const std::vector<float>& table, float* out) const {
        if (width == 1) {
            for (int i = 0; i < count; ++i)
                out[i] = table[samples[p + std::size_t(i)]];
        } else if (width == 2) {
            const auto* s = reinterpret_cast<const uint16_t*>(samples.data()) + p;
            for (int i = 0; i < count; ++i)
                out[i] = table[s[i]];
        } else {
            std::memcpy(out, samples.data() + p * sizeof(float),
                        sizeof(float) * std::size_t(count));
        }
    }
};

/// One 8x8 column of a layer: a leaf whose 512 voxels are all kept with one value becomes an
/// active tile at once (a solid interior would otherwise hold every leaf until a final
/// prune); one with nothing kept and nothing inside is not made.
struct LayerColumn {
    std::unique_ptr<LeafT> leaf;
    bool tile = false;
    float tileValue = 0.f;
};

class SlabPipeline {
public:
    SlabPipeline(io::VolumeSource& source, const BuildOptions& options);

    FloatTree::Ptr run(BuildReport& report);

private:
    /// Reading is split so that the next slab's slices decode while this slab is built:
    /// acquire() takes buffers (main thread only), fill() reads and maps (any thread),
    /// finish() folds the value range in (main thread, after fill()).
    void acquire(int k0, int k1);
    void fill(int k0, int k1);
    /// Stores the stored samples @a stored of slice @a k (read, not yet mapped).
    void store(int k, const float* stored);
    void finish(int k0, int k1);
    SliceData& slice(int k) { return *mSlices[std::size_t(k)]; }
    const SliceData& slice(int k) const { return *mSlices[std::size_t(k)]; }
    void computeBand(int kBegin, int kEnd);
    /// Adds the leaves and tiles of slab [k0, k1) to @a tree, one column at a time.
    void buildLayer(int k0, int k1, FloatTree& tree);
    /// The leaf (or tile, or nothing) of the column at (x0, y0) of slab [k0, k1).
    LayerColumn buildColumn(int k0, int k1, int x0, int y0) const;
    void release(int k);

    io::VolumeSource& mSource;
    const BuildOptions& mOpt;
    const io::VolumeInfo& mInfo;
    /// Stored sample -> value, for the integers of an 8- or 16-bit scan (else empty).
    std::vector<float> mTable;
    std::vector<std::unique_ptr<SliceData>> mSlices; ///< by slice index; null when not held
    std::vector<std::unique_ptr<SliceData>> mPool;
    /// Per-thread scratch of fill() and computeBand(), a slice or four each: owned by the
    /// pipeline (not thread_local), so that it is freed with it before the next pass of a
    /// convert (the colour grid, the write) runs beside gigabytes of grid.
    struct BandScratch {
        std::vector<uint8_t> zflags, flags, band, tmp;
    };
    tbb::enumerable_thread_specific<std::vector<float>> mStored;
    tbb::enumerable_thread_specific<BandScratch> mBandScratch;
    float mMin = std::numeric_limits<float>::infinity();
    float mMax = -std::numeric_limits<float>::infinity();
};

SlabPipeline::SlabPipeline(io::VolumeSource& source, const BuildOptions& options)
    : mSource(source), mOpt(options), mInfo(source.info()), mSlices(std::size_t(mInfo.nz)) {
    const std::size_t entries = mInfo.type == io::SampleType::UInt8    ? 256
                                : mInfo.type == io::SampleType::UInt16 ? 65536
                                                                       : 0;
    mTable.resize(entries);
    for (std::size_t s = 0; s < entries; ++s)
        mTable[s] = float(double(float(s)) * mOpt.mapping.scale + mOpt.mapping.offset);
}

void SlabPipeline::release(int k) {
    auto& held = mSlices[std::size_t(k)];
    if (!held)
        return;
    held->hasBand = false;
    mPool.push_back(std::move(held));
}

void SlabPipeline::acquire(int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
        if (mPool.empty()) {
            mSlices[std::size_t(k)] = std::make_unique<SliceData>();
        } else {
            mSlices[std::size_t(k)] = std::move(mPool.back());
            mPool.pop_back();
        }
    }
}

void SlabPipeline::store(int k, const float* stored) {
    const std::size_t n = mInfo.sliceVoxels();
    SliceData& s = slice(k);
    const double scale = mOpt.mapping.scale, offset = mOpt.mapping.offset;
    const float lower = mOpt.lower, upper = mOpt.upper;
    const bool band = !mOpt.keepsEverything();
    const float largest = mTable.empty() ? -1.f : float(mTable.size() - 1);
    if (band)
        s.flags.resize(n);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    bool integers = !mTable.empty();
    for (std::size_t p = 0; p < n; ++p) {
        const float v0 = stored[p];
        if (!std::isfinite(v0)) {
            const int i = int(p % mInfo.nx), j = int(p / mInfo.nx);
            throw Error(mSource.path(), "slice " + std::to_string(k) + " voxel (" +
                                            std::to_string(i) + ", " + std::to_string(j) +
                                            ") holds " + (std::isnan(v0) ? "NaN" : "Inf") +
                                            "; non-finite samples are refused");
        }
        integers = integers && !std::signbit(v0) && v0 <= largest && v0 == std::floor(v0);
        const float v = float(double(v0) * scale + offset);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        if (band)
            s.flags[p] = uint8_t((v <= upper) | ((v >= lower) << 1));
    }
    // A mapping can take finite samples beyond a float (a scale of 1e38): the grid would hold
    // infinite values, which every reader refuses.
    if (!std::isfinite(lo) || !std::isfinite(hi))
        throw ParameterError("valueMapping",
                             "slice " + std::to_string(k) + ": value = sample * " + text(scale) +
                                 " + " + text(offset) + " leaves a float's range",
                             mSource.path());
    s.lo = lo;
    s.hi = hi;
    if (integers) {
        s.width = mTable.size() == 256 ? 1 : 2;
        s.samples.resize(n * std::size_t(s.width));
        if (s.width == 1) {
            for (std::size_t p = 0; p < n; ++p)
                s.samples[p] = uint8_t(stored[p]);
        } else {
            auto* out = reinterpret_cast<uint16_t*>(s.samples.data());
            for (std::size_t p = 0; p < n; ++p)
                out[p] = uint16_t(stored[p]);
        }
    } else {
        s.width = 4;
        s.samples.resize(n * sizeof(float));
        auto* out = reinterpret_cast<float*>(s.samples.data());
        for (std::size_t p = 0; p < n; ++p)
            out[p] = float(double(stored[p]) * scale + offset);
    }
}

void SlabPipeline::fill(int k0, int k1) {
    const std::size_t n = mInfo.sliceVoxels();
    if (mSource.concurrentSlices()) {
        // Each slice is read into a per-thread buffer, in parallel, and stored compactly.
        tbb::parallel_for(k0, k1, [&](int k) {
            std::vector<float>& stored = mStored.local();
            stored.resize(n);
            mSource.readSlices(k, 1, stored.data());
            store(k, stored.data());
        });
    } else {
        std::vector<float> stored(n * std::size_t(std::max(0, k1 - k0)));
        for (int k = k0; k < k1; ++k)
            mSource.readSlices(k, 1, stored.data() + std::size_t(k - k0) * n);
        tbb::parallel_for(k0, k1,
                          [&](int k) { store(k, stored.data() + std::size_t(k - k0) * n); });
    }
}

void SlabPipeline::finish(int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
        mMin = std::min(mMin, slice(k).lo);
        mMax = std::max(mMax, slice(k).hi);
    }
}

void SlabPipeline::computeBand(int kBegin, int kEnd) {
    kBegin = std::max(kBegin, 0);
    kEnd = std::min(kEnd, mInfo.nz);
    tbb::parallel_for(kBegin, kEnd, [&](int k) {
        SliceData& s = slice(k);
        if (s.hasBand)
            return;
        const std::size_t n = mInfo.sliceVoxels();
        // The 3x3x3 neighbourhood holds a value <= upper and one >= lower exactly when the OR
        // of the voxels' flags over it is 3: the OR along z over k-1..k+1 first, then 3x3 in
        // the slice. Transient per-thread buffers (a byte per voxel): only the band is kept.
        BandScratch& scratch = mBandScratch.local();
        std::vector<uint8_t>& zflags = scratch.zflags;
        std::vector<uint8_t>& flags = scratch.flags;
        std::vector<uint8_t>& band = scratch.band;
        std::vector<uint8_t>& tmp = scratch.tmp;
        zflags.resize(n);
        const uint8_t* a = slice(std::max(0, k - 1)).flags.data();
        const uint8_t* b = s.flags.data();
        const uint8_t* c = slice(std::min(mInfo.nz - 1, k + 1)).flags.data();
        for (std::size_t p = 0; p < n; ++p)
            zflags[p] = uint8_t(a[p] | b[p] | c[p]);
        auto orOp = [](uint8_t x, uint8_t y) { return uint8_t(x | y); };
        flags.resize(n);
        boxReduce2D(zflags.data(), flags.data(), mInfo.nx, mInfo.ny, 1, orOp, tmp);
        band.resize(n);
        for (std::size_t p = 0; p < n; ++p)
            band[p] = uint8_t(flags[p] == 3);
        s.bandXY.resize(n);
        boxReduce2D(band.data(), s.bandXY.data(), mInfo.nx, mInfo.ny, mOpt.halo, orOp, tmp);
        s.hasBand = true;
    });
}

LayerColumn SlabPipeline::buildColumn(int k0, int k1, int x0, int y0) const {
    const int nx = mInfo.nx, ny = mInfo.ny, nz = mInfo.nz, h = mOpt.halo;
    const bool all = mOpt.keepsEverything();
    const float upper = mOpt.upper;
    const int x1 = std::min(nx, x0 + kLeaf), y1 = std::min(ny, y0 + kLeaf);
    const int w = x1 - x0;
    const bool fullColumn = k1 - k0 == kLeaf && w == kLeaf && y1 - y0 == kLeaf;
    // The column's values and kept flags (the band within the halo along z too), voxel
    // (i, j, k) at ((k - k0) * 8 + j - y0) * 8 + i - x0.
    float value[kLeaf * kLeaf * kLeaf];
    uint8_t kept[kLeaf * kLeaf * kLeaf];
    for (int k = k0; k < k1; ++k)
        for (int j = y0; j < y1; ++j) {
            const std::size_t p = std::size_t(j) * nx + x0;
            const int q = ((k - k0) * kLeaf + j - y0) * kLeaf;
            slice(k).values(p, w, mTable, value + q);
            if (all)
                continue;
            std::memcpy(kept + q, slice(k).bandXY.data() + p, std::size_t(w));
            for (int z = std::max(0, k - h); z <= std::min(nz - 1, k + h); ++z) {
                if (z == k)
                    continue;
                const uint8_t* b = slice(z).bandXY.data() + p;
                for (int i = 0; i < w; ++i)
                    kept[q + i] |= b[i];
            }
        }
    // Calls f(ijk, value, kept) for every voxel of the column inside the volume.
    auto visit = [&](auto&& f) {
        for (int k = k0; k < k1; ++k)
            for (int j = y0; j < y1; ++j)
                for (int i = x0; i < x1; ++i) {
                    const int q = ((k - k0) * kLeaf + j - y0) * kLeaf + i - x0;
                    f(Coord(i, j, k), value[q], all || kept[q]);
                }
    };
    int keptCount = 0, insideCount = 0;
    bool constant = true;
    const float first = value[0];
    visit([&](const Coord&, float v, bool on) {
        keptCount += on;
        insideCount += !on && v > upper;
        constant &= v == first;
    });
    LayerColumn col;
    if (keptCount == 0 && insideCount == 0)
        return col;
    if (fullColumn && constant && keptCount == kLeaf * kLeaf * kLeaf) {
        col.tile = true;
        col.tileValue = first;
        return col;
    }
    col.leaf = std::make_unique<LeafT>(Coord(x0, y0, k0), 0.f, false);
    float* data = col.leaf->buffer().data();
    auto& mask = col.leaf->getValueMask();
    visit([&](const Coord& ijk, float v, bool on) {
        const openvdb::Index offset = LeafT::coordToOffset(ijk);
        if (on) {
            data[offset] = v;
            mask.setOn(offset);
        } else if (v > upper) {
            data[offset] = kInsideMark;
        }
    });
    return col;
}

void SlabPipeline::buildLayer(int k0, int k1, FloatTree& tree) {
    // One leaf per 8x8 column of the layer, built in parallel, then added in order.
    const int bx = (mInfo.nx + kLeaf - 1) / kLeaf, by = (mInfo.ny + kLeaf - 1) / kLeaf;
    std::vector<LayerColumn> columns(std::size_t(bx) * by);
    tbb::parallel_for(0, bx * by, [&](int c) {
        columns[std::size_t(c)] = buildColumn(k0, k1, (c % bx) * kLeaf, (c / bx) * kLeaf);
    });
    for (std::size_t c = 0; c < columns.size(); ++c) {
        LayerColumn& col = columns[c];
        if (col.leaf) {
            tree.addLeaf(col.leaf.release());
        } else if (col.tile) {
            const Coord origin(int(c % std::size_t(bx)) * kLeaf, int(c / std::size_t(bx)) * kLeaf,
                               k0);
            tree.addTile(/*level=*/1, origin, col.tileValue, /*active=*/true);
        }
    }
}

FloatTree::Ptr SlabPipeline::run(BuildReport& report) {
    auto tree = std::make_shared<FloatTree>(0.f);
    const int nz = mInfo.nz, h = mOpt.halo;
    const bool all = mOpt.keepsEverything();
    const int zBegin = mOpt.slices ? mOpt.slices->begin : 0;
    const int zEnd = mOpt.slices ? mOpt.slices->end : nz;
    // Slices slab [k0, k1) needs read: itself, plus the halo and band margin beyond it (on
    // both sides: a slab of a split conversion has neighbours below it too).
    auto needed = [&](int k1) { return std::min(nz, all ? k1 : k1 + h + 1); };
    const int readFrom = all ? zBegin : std::max(0, zBegin - h - 1);
    int read = needed(std::min(zEnd, zBegin + kLeaf));
    acquire(readFrom, read);
    fill(readFrom, read);
    finish(readFrom, read);
    for (int k0 = zBegin; k0 < zEnd; k0 += kLeaf) {
        const int k1 = std::min(zEnd, k0 + kLeaf);
        // Read ahead what the next slab needs while this one is built; the two touch
        // disjoint slices.
        const int next = needed(std::min(zEnd, k1 + kLeaf));
        acquire(read, next);
        tbb::task_group ahead;
        ahead.run([this, read, next] { fill(read, next); });
        try {
            if (!all)
                computeBand(k0 - h, k1 + h);
            buildLayer(k0, k1, *tree);
        } catch (...) {
            ahead.wait();
            throw;
        }
        ahead.wait();
        finish(read, next);
        read = next;
        // Keep what the next slab still reads: the bands of its halo (from k1 - h) and the
        // flags its first new band test reads (slice k1 + h - 1).
        const int keepFrom = all ? k1 : std::min(k1 - h, k1 + h - 1);
        for (int k = std::max(0, k0 - h - 1); k < keepFrom; ++k)
            release(k);
        if (mOpt.progress)
            mOpt.progress(k1 - zBegin, zEnd - zBegin);
    }

    report.minValue = mMin;
    report.maxValue = mMax;
    if (mOpt.slices) {
        // Unfinished: the merge finishes the whole. Pruning now only shrinks the part (the
        // merge prunes again, and the value changes it makes are per value).
        openvdb::tools::prune(*tree);
        report.background = 0.f;
    } else {
        report.background = finishTree(*tree, mMin, mMax);
    }
    return tree;
}

} // namespace

float finishTree(FloatTree& tree, float dataMin, float dataMax) {
    openvdb::tree::LeafManager<FloatTree> leaves(tree);
    leaves.foreach ([dataMax](LeafT& leaf, size_t) {
        for (auto it = leaf.beginValueOff(); it; ++it)
            if (*it == kInsideMark)
                it.setValue(dataMax);
    });
    // Tiles too: a pruned slab turns a leaf that is all marks into one marked tile.
    auto tiles = tree.beginValueOff();
    tiles.setMaxDepth(FloatTree::ValueOffIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles)
        if (*tiles == kInsideMark)
            tiles.setValue(dataMax);
    const float background = std::min(0.f, dataMin);
    if (background != 0.f)
        openvdb::tools::changeBackground(tree, background);
    openvdb::tools::prune(tree);
    return background;
}

FloatGrid::Ptr buildGrid(io::VolumeSource& source, const BuildOptions& options,
                         BuildReport* report) {
    const auto start = std::chrono::steady_clock::now();
    const io::VolumeInfo& info = source.info();
    if (info.nx <= 0 || info.ny <= 0 || info.nz <= 0)
        throw Error(source.path(), "volume has no voxels");
    if (options.halo < 0)
        throw ParameterError("halo", "halo must not be negative");
    if (!(options.lower <= options.upper))
        throw ParameterError("isoRange", "lower bound is above the upper bound");
    if (const auto& r = options.slices;
        r && (r->begin < 0 || r->begin >= r->end || r->end > info.nz || r->begin % kLeaf != 0))
        throw ParameterError("slab", "slices " + std::to_string(r->begin) + "-" +
                                         std::to_string(r->end - 1) +
                                         " are not a slab of 8-slice layers of the " +
                                         std::to_string(info.nz) + " slices");
    auto transform = options.indexToWorld ? makeTransform(*options.indexToWorld)
                                          : makeTransform(options.spacing, options.origin);
    // The pipeline holds a few slices and per-thread scratch slices at once: at least eight.
    core::requireMemory(double(info.sliceVoxels()) * sizeof(float) * 8.0,
                        "slices of " + std::to_string(info.nx) + "x" + std::to_string(info.ny) +
                            " voxels",
                        source.path());

    BuildReport local;
    SlabPipeline pipeline(source, options);
    FloatTree::Ptr tree = pipeline.run(local);

    auto grid = FloatGrid::create(tree);
    grid->setTransform(transform);
    grid->setName(options.gridName);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);

    local.activeVoxels = tree->activeVoxelCount();
    local.leafNodes = tree->leafCount();
    local.activeTiles = tree->activeTileCount();
    local.memoryBytes = std::size_t(tree->memUsage());
    local.denseBytes = info.sliceVoxels() * std::size_t(info.nz) * sizeof(float);
    local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (report)
        *report = local;
    return grid;
}

} // namespace scanvdb::volume
