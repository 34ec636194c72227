#pragma once

/// @file Slab.h
/// @brief A conversion split into z-ranges ("slabs") that separate processes or machines
/// build, and the merge that makes of them the grid one run would have made.
///
/// Slab K of N (K from 0) holds the 8-slice leaf layers K*L/N .. (K+1)*L/N - 1 of the
/// volume's L = ceil(nz / 8) layers, so that every leaf and tile lies in one slab. It is built
/// from its own slices plus the halo and band margin beyond them (GridBuilder.h), so its
/// voxels (values and active states) are those of the whole run. What only the whole volume
/// knows (the data's minimum and maximum, hence the background and the value of dropped
/// voxels above the band) is stamped as metadata and settled by mergeSlabs(), which finishes
/// the union exactly as buildGrid() finishes a whole volume: the merged grid equals the
/// single run's voxel for voxel, and holds the same metadata.

#include <scanvdb/volume/GridBuilder.h>

#include <openvdb/openvdb.h>

#include <string>
#include <vector>

namespace scanvdb::volume {

/// Slab index of count (index from 0).
struct SlabSpec {
    int index = 0;
    int count = 1;
};

/// The slices of slab @a slab of a volume of @a nz slices. Throws ParameterError("slab")
/// unless 0 <= index < count <= the number of 8-slice layers.
SliceRange slabSlices(const SlabSpec& slab, int nz);

/// Records on a slab's grid what mergeSlabs() needs: `slab_index`, `slab_count`,
/// `slab_z_begin`, `slab_z_end`, `slab_volume_dims` (the whole volume's nx, ny, nz),
/// `slab_sample_min`, `slab_sample_max` (of the samples the slab read) and `slab_half` (the
/// whole grid is to be saved as half float).
void stampSlabMetadata(openvdb::GridBase& grid, const SlabSpec& slab, const SliceRange& slices,
                       const openvdb::Vec3i& volumeDims, const BuildReport& report, bool saveHalf);

/// One slab's grid and the file it came from (named in errors).
struct SlabPart {
    std::string path;
    openvdb::FloatGrid::Ptr grid;
};

/// The whole grid from all slabs of one split conversion, in any order. Throws
/// scanvdb::Error naming a file when a part is no slab, when the parts are of different
/// splits or conversions (count, volume size, grid name, transform or any other metadata),
/// when a slab is given twice, when one is missing (a hole) or when their slices overlap.
openvdb::FloatGrid::Ptr mergeSlabs(const std::vector<SlabPart>& parts);

} // namespace scanvdb::volume
