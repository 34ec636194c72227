#pragma once

/// @file ColorGrid.h
/// @brief The Vec3 grid `color` of a colour scan (RGB slice stacks and mosaics) beside its
/// scalar `density`, with the same sparsity, so that Blender's Principled Volume (Color
/// Attribute `color`) shows the scan's own colours.

#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/io/VolumeSource.h>
#include <scanvdb/volume/GridBuilder.h>

#include <openvdb/openvdb.h>

namespace scanvdb::volume {

/// The grid `color` (Vec3 of R, G, B: each stored value mapped by @a mapping, e.g. 8-bit to
/// [0, 1], then, when @a srgb, decoded from the sRGB curve to the linear values renderers
/// shade with) active exactly where @a density is active, with the same transform. Its
/// inactive voxels are (0, 0, 0). @a rgb is the scan opened again for its colour
/// (io::ChannelChoice::Rgb): each slice decodes once more for all three channels and fills
/// its plane of the leaves it crosses (one slice of three planes in memory per thread, as
/// bytes for an 8-bit scan; a stack's slices decode in parallel). Throws scanvdb::Error naming the
/// file when @a rgb does not deliver three channels or a slice cannot be read.
openvdb::Vec3SGrid::Ptr buildColorGrid(const openvdb::FloatGrid& density, io::VolumeSource& rgb,
                                       const ValueMapping& mapping, bool srgb);

/// True when samples of @a type mapped by @a mapping are sRGB-encoded colours: integers mapped
/// by their default mapping (images store sRGB). Float images hold linear values, and a
/// mapping of the user's own says what the numbers mean, so they are taken as they are.
bool mapsToSrgb(io::SampleType type, const ValueMapping& mapping);

/// buildColorGrid() of the scan @a scan names, opened again for its R, G and B, decoded from
/// sRGB when mapsToSrgb().
openvdb::Vec3SGrid::Ptr buildScanColorGrid(const openvdb::FloatGrid& density,
                                           const io::SourceOptions& scan,
                                           const ValueMapping& mapping);

/// The sRGB transfer curve undone: an encoded value in [0, 1] to linear.
float srgbDecode(float encoded);

} // namespace scanvdb::volume
