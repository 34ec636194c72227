#include <scanvdb/volume/GridBuilder.h>

#include <scanvdb/core/Error.h>

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

namespace scanvdb::volume {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;
using LeafT = FloatTree::LeafNodeType;

ValueMapping defaultMapping(io::SampleType type)
{
    ValueMapping m;
    if (io::isIntegerType(type)) m.scale = 1.0 / io::typeMaximum(type);
    return m;
}

openvdb::math::Transform::Ptr makeTransform(const openvdb::Vec3d& spacing,
                                            const openvdb::Vec3d& origin)
{
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(spacing[a]) || spacing[a] <= 0.0)
            throw Error("--spacing", "voxel spacing must be finite and positive, got " +
                                         std::to_string(spacing[a]));
        if (!std::isfinite(origin[a])) throw Error("--origin", "origin must be finite");
    }
    openvdb::math::MapBase::Ptr map;
    if (spacing[0] == spacing[1] && spacing[1] == spacing[2])
        map = std::make_shared<openvdb::math::UniformScaleTranslateMap>(spacing[0], origin);
    else
        map = std::make_shared<openvdb::math::ScaleTranslateMap>(spacing, origin);
    return std::make_shared<openvdb::math::Transform>(map);
}

namespace {

constexpr int kLeaf = int(LeafT::DIM); // 8
/// Marks a dropped voxel above the band until the data maximum is known.
constexpr float kInsideMark = std::numeric_limits<float>::max();

/// out(i,j) = op over the (2r+1)^2 box around (i,j), clipped to the slice (separable).
template <typename T, typename Op>
void boxReduce2D(const T* in, T* out, int nx, int ny, int r, Op op, std::vector<T>& tmp)
{
    tmp.resize(std::size_t(nx) * ny);
    for (int j = 0; j < ny; ++j) {
        const T* row = in + std::size_t(j) * nx;
        T* t = tmp.data() + std::size_t(j) * nx;
        for (int i = 0; i < nx; ++i) {
            T acc = row[i];
            for (int d = std::max(0, i - r); d <= std::min(nx - 1, i + r); ++d) acc = op(acc, row[d]);
            t[i] = acc;
        }
    }
    for (int j = 0; j < ny; ++j) {
        T* o = out + std::size_t(j) * nx;
        std::memcpy(o, tmp.data() + std::size_t(j) * nx, sizeof(T) * nx);
        for (int d = std::max(0, j - r); d <= std::min(ny - 1, j + r); ++d) {
            const T* t = tmp.data() + std::size_t(d) * nx;
            for (int i = 0; i < nx; ++i) o[i] = op(o[i], t[i]);
        }
    }
}

struct SliceData {
    std::vector<float> values;
    std::vector<float> min2, max2; ///< 3x3 neighbourhood min and max within the slice
    std::vector<uint8_t> bandXY;   ///< band test of this slice, dilated by the halo in x and y
    float lo = 0.f, hi = 0.f;
};

class SlabPipeline {
public:
    SlabPipeline(io::VolumeSource& source, const BuildOptions& options)
        : mSource(source), mOpt(options), mInfo(source.info())
    {
    }

    FloatTree::Ptr run(BuildReport& report);

private:
    void readUpTo(int kEnd);
    SliceData& slice(int k) { return mSlices.at(k); }
    void computeMinMax(int kBegin, int kEnd);
    void computeBand(int kBegin, int kEnd);
    void buildLayer(int k0, int k1, FloatTree& tree);

    io::VolumeSource& mSource;
    const BuildOptions& mOpt;
    const io::VolumeInfo& mInfo;
    std::map<int, SliceData> mSlices;
    int mNextRead = 0;
    float mMin = std::numeric_limits<float>::infinity();
    float mMax = -std::numeric_limits<float>::infinity();
};

void SlabPipeline::readUpTo(int kEnd)
{
    kEnd = std::min(kEnd, mInfo.nz);
    if (kEnd <= mNextRead) return;
    const int k0 = mNextRead, count = kEnd - k0;
    const std::size_t n = mInfo.sliceVoxels();
    std::vector<float> chunk(n * std::size_t(count));
    mSource.readSlices(k0, count, chunk.data());
    for (int k = k0; k < kEnd; ++k) mSlices[k];
    tbb::parallel_for(k0, kEnd, [&](int k) {
        SliceData& s = mSlices.at(k);
        s.values.assign(chunk.begin() + std::ptrdiff_t(n * (k - k0)),
                        chunk.begin() + std::ptrdiff_t(n * (k - k0 + 1)));
        const double scale = mOpt.mapping.scale, offset = mOpt.mapping.offset;
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (std::size_t p = 0; p < n; ++p) {
            const float stored = s.values[p];
            if (!std::isfinite(stored)) {
                const int i = int(p % mInfo.nx), j = int(p / mInfo.nx);
                throw Error(mSource.path(), "slice " + std::to_string(k) + " voxel (" +
                                                std::to_string(i) + ", " + std::to_string(j) +
                                                ") holds " + (std::isnan(stored) ? "NaN" : "Inf") +
                                                "; non-finite samples are refused");
            }
            const float v = float(double(stored) * scale + offset);
            s.values[p] = v;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        s.lo = lo;
        s.hi = hi;
    });
    for (int k = k0; k < kEnd; ++k) {
        mMin = std::min(mMin, mSlices.at(k).lo);
        mMax = std::max(mMax, mSlices.at(k).hi);
    }
    mNextRead = kEnd;
}

void SlabPipeline::computeMinMax(int kBegin, int kEnd)
{
    kBegin = std::max(kBegin, 0);
    kEnd = std::min(kEnd, mInfo.nz);
    tbb::parallel_for(kBegin, kEnd, [&](int k) {
        SliceData& s = slice(k);
        if (!s.min2.empty()) return;
        const std::size_t n = mInfo.sliceVoxels();
        std::vector<float> tmp;
        s.min2.resize(n);
        s.max2.resize(n);
        boxReduce2D(s.values.data(), s.min2.data(), mInfo.nx, mInfo.ny, 1,
                    [](float a, float b) { return std::min(a, b); }, tmp);
        boxReduce2D(s.values.data(), s.max2.data(), mInfo.nx, mInfo.ny, 1,
                    [](float a, float b) { return std::max(a, b); }, tmp);
    });
}

void SlabPipeline::computeBand(int kBegin, int kEnd)
{
    kBegin = std::max(kBegin, 0);
    kEnd = std::min(kEnd, mInfo.nz);
    tbb::parallel_for(kBegin, kEnd, [&](int k) {
        SliceData& s = slice(k);
        if (!s.bandXY.empty()) return;
        const std::size_t n = mInfo.sliceVoxels();
        std::vector<uint8_t> band(n);
        const int za = std::max(0, k - 1), zb = std::min(mInfo.nz - 1, k + 1);
        for (std::size_t p = 0; p < n; ++p) {
            float lo = s.min2[p], hi = s.max2[p];
            for (int z = za; z <= zb; ++z) {
                lo = std::min(lo, mSlices.at(z).min2[p]);
                hi = std::max(hi, mSlices.at(z).max2[p]);
            }
            band[p] = uint8_t(lo <= mOpt.upper && hi >= mOpt.lower);
        }
        std::vector<uint8_t> tmp;
        s.bandXY.resize(n);
        boxReduce2D(band.data(), s.bandXY.data(), mInfo.nx, mInfo.ny, mOpt.halo,
                    [](uint8_t a, uint8_t b) { return uint8_t(a | b); }, tmp);
    });
}

void SlabPipeline::buildLayer(int k0, int k1, FloatTree& tree)
{
    const int nx = mInfo.nx, ny = mInfo.ny, h = mOpt.halo;
    const std::size_t n = mInfo.sliceVoxels();
    const bool all = mOpt.keepsEverything();

    // kept[k - k0][p]: the voxel is active (band within the halo along z too).
    std::vector<std::vector<uint8_t>> kept(std::size_t(k1 - k0));
    if (!all) {
        tbb::parallel_for(k0, k1, [&](int k) {
            std::vector<uint8_t>& out = kept[std::size_t(k - k0)];
            out = slice(k).bandXY;
            for (int z = std::max(0, k - h); z <= std::min(mInfo.nz - 1, k + h); ++z) {
                if (z == k) continue;
                const std::vector<uint8_t>& b = slice(z).bandXY;
                for (std::size_t p = 0; p < n; ++p) out[p] |= b[p];
            }
        });
    }

    const int bx = (nx + kLeaf - 1) / kLeaf, by = (ny + kLeaf - 1) / kLeaf;
    std::vector<std::unique_ptr<LeafT>> leaves(std::size_t(bx) * by);
    const float upper = mOpt.upper;
    tbb::parallel_for(0, bx * by, [&](int c) {
        const int x0 = (c % bx) * kLeaf, y0 = (c / bx) * kLeaf;
        std::unique_ptr<LeafT> leaf;
        for (int k = k0; k < k1; ++k) {
            const std::vector<float>& v = slice(k).values;
            for (int j = y0; j < std::min(ny, y0 + kLeaf); ++j) {
                for (int i = x0; i < std::min(nx, x0 + kLeaf); ++i) {
                    const std::size_t p = std::size_t(j) * nx + i;
                    const bool on = all || kept[std::size_t(k - k0)][p];
                    if (!on && !(v[p] > upper)) continue;
                    if (!leaf) leaf = std::make_unique<LeafT>(Coord(x0, y0, k0), 0.f, false);
                    const openvdb::Index offset = LeafT::coordToOffset(Coord(i, j, k));
                    if (on) leaf->setValueOn(offset, v[p]);
                    else leaf->setValueOff(offset, kInsideMark);
                }
            }
        }
        leaves[std::size_t(c)] = std::move(leaf);
    });
    for (auto& leaf : leaves)
        if (leaf) tree.addLeaf(leaf.release());
}

FloatTree::Ptr SlabPipeline::run(BuildReport& report)
{
    auto tree = std::make_shared<FloatTree>(0.f);
    const int nz = mInfo.nz, h = mOpt.halo;
    const bool all = mOpt.keepsEverything();
    for (int k0 = 0; k0 < nz; k0 += kLeaf) {
        const int k1 = std::min(nz, k0 + kLeaf);
        if (all) {
            readUpTo(k1);
        } else {
            readUpTo(k1 + h + 1);
            computeMinMax(k0 - h - 1, k1 + h + 1);
            computeBand(k0 - h, k1 + h);
        }
        buildLayer(k0, k1, *tree);
        // Keep what the next slab's band and halo still read.
        const int keepFrom = all ? k1 : k1 - h - 1;
        for (auto it = mSlices.begin(); it != mSlices.end() && it->first < keepFrom;)
            it = mSlices.erase(it);
        if (mOpt.progress) mOpt.progress(k1, nz);
    }

    const float dataMax = mMax;
    openvdb::tree::LeafManager<FloatTree> leaves(*tree);
    leaves.foreach ([dataMax](LeafT& leaf, size_t) {
        for (auto it = leaf.beginValueOff(); it; ++it)
            if (*it == kInsideMark) it.setValue(dataMax);
    });
    const float background = std::min(0.f, mMin);
    if (background != 0.f) openvdb::tools::changeBackground(*tree, background);
    openvdb::tools::prune(*tree);

    report.minValue = mMin;
    report.maxValue = mMax;
    report.background = background;
    return tree;
}

} // namespace

FloatGrid::Ptr buildGrid(io::VolumeSource& source, const BuildOptions& options,
                         BuildReport* report)
{
    const auto start = std::chrono::steady_clock::now();
    const io::VolumeInfo& info = source.info();
    if (info.nx <= 0 || info.ny <= 0 || info.nz <= 0)
        throw Error(source.path(), "volume has no voxels");
    if (options.halo < 0) throw Error("--halo", "halo must not be negative");
    if (!(options.lower <= options.upper))
        throw Error("--iso-range", "lower bound is above the upper bound");
    auto transform = makeTransform(options.spacing, options.origin);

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
    if (report) *report = local;
    return grid;
}

} // namespace scanvdb::volume
