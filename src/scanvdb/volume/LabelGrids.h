#pragma once

/// @file LabelGrids.h
/// @brief A segmentation (integer labels) as one fog grid per label: 1 inside, 0 outside.
///
/// Each label is one more pass over the source through GridBuilder (a VolumeSource that
/// reports value == label), so memory stays at one grid being built plus its slabs, and every
/// grid keeps only the label's voxels and a halo around them. Label 0 is the background and
/// gets no grid.

#include <scanvdb/volume/GridBuilder.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace scanvdb::volume {

struct LabelGrid {
    int label = 0;
    openvdb::FloatGrid::Ptr grid;
    openvdb::Index64 labelVoxels = 0; ///< voxels holding the label
};

/// Opens a fresh reader of the same input: one per pass.
using SourceOpener = std::function<std::unique_ptr<io::VolumeSource>()>;

/// The distinct non-zero labels of the source, in increasing order. Throws scanvdb::Error
/// naming the source when a value is not an integer or there are more than @a maxLabels.
std::vector<int> findLabels(io::VolumeSource& source, int maxLabels = 1000);

/// One grid per label of @a labels, named from @a names ("label_N" when unnamed), with the
/// transform @a base would give (its spacing, origin or scanner map; its band is replaced).
std::vector<LabelGrid> buildLabelGrids(const SourceOpener& open, const std::vector<int>& labels,
                                       const std::map<int, std::string>& names,
                                       const BuildOptions& base);

} // namespace scanvdb::volume
