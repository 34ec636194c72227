#pragma once

/// @file GridMetadata.h
/// @brief What a converted grid records about itself, and the world's up axis.
///
/// A .vdb outlives the command that made it: the grid carries where its samples came from and
/// how they were mapped and kept, so that `info` can say it and a later run can check it.

#include <scanvdb/core/NameTable.h>
#include <scanvdb/io/VolumeSource.h>
#include <scanvdb/volume/GridBuilder.h>

#include <openvdb/openvdb.h>

namespace scanvdb::volume {

/// The world's up axis. Z: scanvdb's and Blender's (slices stack along +z). Y: Houdini's; the
/// world is turned so that the scan's z axis becomes +Y.
enum class UpAxis { Z, Y };
inline constexpr core::NameTable<UpAxis, 2> kUpAxisNames{
    "upAxis", "up axis", {{{UpAxis::Z, "z"}, {UpAxis::Y, "y"}}}};

/// Writes `scanvdb_version` and `up_axis`: what every grid scanvdb writes carries.
void stampProvenance(openvdb::GridBase& grid, UpAxis up);

/// stampProvenance() plus the source (`source`, `source_format`, `source_layout`,
/// `source_type`, `source_dims`) and the build (`spacing`, `origin`, `value_scale`,
/// `value_offset`, `band_lower`, `band_upper`, `halo`), and for scanner input its geometry
/// (`world_frame`, the row-major 4x4 `index_to_world`) and units (`value_unit`,
/// `rescale_slope`, `rescale_intercept`).
void stampBuildMetadata(openvdb::GridBase& grid, const io::VolumeSource& source,
                        const BuildOptions& build, UpAxis up);

/// For UpAxis::Y, turns the grid's transform by -90 degrees about x, so (x, y, z) becomes
/// (x, z, -y) and the scan's z (its up) becomes +Y. UpAxis::Z changes nothing.
void applyUpAxis(openvdb::GridBase& grid, UpAxis up);

} // namespace scanvdb::volume
