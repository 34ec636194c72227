#pragma once

/// @file ValueRange.h
/// @brief The range of a float grid's values, measured in one pass over every value, and the
/// record of it that scanvdb writes into its own files, so that a reader that leaves the
/// voxels on disk still knows it.
///
/// A render needs the range before its first ray (the grey scale of slices and x-rays, the
/// refusal of an iso-value outside it, the flat-spot threshold of the normals), and the
/// renderer refuses any non-finite value. Measuring both reads every voxel; a file that
/// records them lets a render read only the leaves its rays reach.

#include <openvdb/openvdb.h>

#include <optional>

namespace scanvdb::volume {

/// Smallest and largest of a grid's values.
struct ValueRange {
    float min = 0.f, max = 0.f;
};

/// The range of the finite values, and whether every value is finite (NaN and infinities are
/// left out of the range).
struct ValueScan : ValueRange {
    bool finite = true;
};

/// The range of every value of @a grid: the background, every tile (active or not, at every
/// level) and all 512 values of every leaf (active or not: filters read both near a surface).
/// @warning Runs in parallel over the leaves; the grid must not change meanwhile. Reads every
/// leaf buffer (a delayed-load grid loads them all).
ValueScan scanValues(const openvdb::FloatGrid& grid);

/// Name of the grid metadata (a Vec2s: min, max) holding the range of a grid's values as
/// scanValues() measured it when the file was written.
extern const char* const kValueRangeMetaName;

/// Sets kValueRangeMetaName on @a grid, about to be written, to scanValues() of it when it is a
/// float grid whose values are all finite and not saved as half floats (its values then read
/// back exactly as measured); otherwise removes it, so that no grid carries a range its file
/// does not hold.
void stampValueRange(openvdb::GridBase& grid);

/// The range @a grid's metadata records, when it records one. Only a reader that knows the
/// file is the one scanvdb wrote (its checksum verified) may trust it: a tool that rewrites
/// the voxels may keep the metadata as it was.
std::optional<ValueRange> recordedValueRange(const openvdb::GridBase& grid);

} // namespace scanvdb::volume
