#include <scanvdb/volume/LabelGrids.h>

#include <scanvdb/core/Error.h>

#include <cmath>
#include <set>
#include <vector>

namespace scanvdb::volume {

namespace {

/// The source seen through one label: 1 where the value equals it, else 0.
class LabelSource : public io::VolumeSource {
public:
    LabelSource(io::VolumeSource& inner, int label)
        : mInner(inner), mLabel(float(label)), mInfo(inner.info()) {
        mInfo.physicalValues = true;
        mInfo.type = io::SampleType::Float;
    }
    const io::VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mInner.path(); }
    bool concurrentSlices() const override { return mInner.concurrentSlices(); }
    void readSlices(int k0, int count, float* out) override {
        mInner.readSlices(k0, count, out);
        const std::size_t n = mInfo.sliceVoxels() * std::size_t(count);
        for (std::size_t p = 0; p < n; ++p)
            out[p] = out[p] == mLabel ? 1.f : 0.f;
    }

private:
    io::VolumeSource& mInner;
    float mLabel;
    io::VolumeInfo mInfo;
};

} // namespace

std::vector<int> findLabels(io::VolumeSource& source, int maxLabels) {
    const io::VolumeInfo& info = source.info();
    std::vector<float> slice(info.sliceVoxels());
    std::set<int> labels;
    for (int k = 0; k < info.nz; ++k) {
        source.readSlices(k, 1, slice.data());
        for (float v : slice) {
            if (v == 0.f)
                continue;
            if (!(std::abs(v) < 1e9f) || v != std::floor(v))
                throw Error(source.path(), "slice " + std::to_string(k) + " holds " +
                                               std::to_string(v) +
                                               ": a label volume holds integers");
            labels.insert(int(v));
            if (int(labels.size()) > maxLabels)
                throw Error(source.path(), "holds more than " + std::to_string(maxLabels) +
                                               " distinct labels: not a segmentation");
        }
    }
    return {labels.begin(), labels.end()};
}

std::vector<LabelGrid> buildLabelGrids(const SourceOpener& open, const std::vector<int>& labels,
                                       const std::map<int, std::string>& names,
                                       const BuildOptions& base) {
    std::vector<LabelGrid> out;
    for (int label : labels) {
        auto source = open();
        LabelSource view(*source, label);
        BuildOptions b = base;
        b.mapping = ValueMapping{};
        b.lower = 0.5f; // keep the label's voxels (and the halo around them)
        b.upper = std::numeric_limits<float>::infinity();
        const auto named = names.find(label);
        b.gridName = named != names.end() ? named->second : "label_" + std::to_string(label);
        BuildReport report;
        LabelGrid g;
        g.label = label;
        g.grid = buildGrid(view, b, &report);
        g.grid->insertMeta("label", openvdb::Int32Metadata(label));
        openvdb::Index64 count = 0;
        for (auto it = g.grid->cbeginValueOn(); it; ++it)
            if (*it == 1.f)
                count += it.getVoxelCount();
        g.labelVoxels = count;
        out.push_back(std::move(g));
    }
    return out;
}

} // namespace scanvdb::volume
