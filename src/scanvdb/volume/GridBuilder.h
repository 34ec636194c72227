#pragma once

/// @file GridBuilder.h
/// @brief Streams a VolumeSource into a sparse OpenVDB FloatGrid, slab by slab.
///
/// The grid keeps only what a scene needs. A voxel is kept (active) when it lies within
/// `halo` voxels (Chebyshev distance) of the "band": the voxels whose 3x3x3 neighbourhood
/// holds values both <= upper and >= lower, i.e. every corner of a cell the iso-surface of
/// some iso in [lower, upper] can cross. Within the band the kept values are exact, so with
/// halo h the following equal the dense volume's wherever they matter (at any point of a
/// cell that can hold such an iso-surface):
///   h = 0: trilinear values;
///   h = 1: + central-difference (CD2) gradients interpolated trilinearly, Catmull-Rom values;
///   h = 2: + CD2 gradients interpolated with Catmull-Rom (the renderer's default);
///   h = 3: + CD4 gradients, and so on, one ring per extra stencil radius.
/// Dropped voxels below the band become inactive background (min(0, data minimum)), dropped
/// voxels above it become an inactive "inside" value (the data maximum), so no iso-value in
/// [lower, upper] sees a new crossing. Constant regions collapse into tiles.
///
/// Streaming: slices are read once, in order, in slabs of 8 (one leaf layer); the pipeline
/// holds the slab, the few slices either side that the 3x3x3 band test and the halo need, and
/// the next slab (read while this one is built), so peak memory is the output grid plus a few
/// slabs, never the dense volume. A held slice costs its samples in the scan's own type (one
/// byte each for 8-bit integers, two for 16-bit; four, as mapped floats, otherwise) plus two
/// bytes per voxel of band test, so the window of an 8-bit stack weighs less than two slabs
/// of floats.

#include <scanvdb/io/VolumeSource.h>

#include <openvdb/openvdb.h>

#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace scanvdb::volume {

/// Stored sample -> grid value: value = stored * scale + offset.
struct ValueMapping {
    double scale = 1.0;
    double offset = 0.0;
};

/// Integers map to [0,1] by the type's maximum; floats keep their values.
ValueMapping defaultMapping(io::SampleType type);

/// The automatic lower bound of the kept band, as a fraction of full scale.
inline constexpr float kAutomaticThreshold = 0.05f;

/// The kept band's lower bound when the caller names none: integer scans under the default
/// mapping (values in [0, 1]) drop values below kAutomaticThreshold, which keeps scanner air
/// noise out (a few counts of 255 on MRI); physical units (a custom mapping) and float data
/// have no safe universal cut, so they keep everything (-inf).
float automaticLowerBound(io::SampleType type, bool defaultMapping);

/// Slices [begin, end) of a volume.
struct SliceRange {
    int begin = 0;
    int end = 0;
};

struct BuildOptions {
    ValueMapping mapping;
    /// The iso band to keep; the default (-inf, +inf) keeps every voxel active.
    float lower = -std::numeric_limits<float>::infinity();
    float upper = std::numeric_limits<float>::infinity();
    int halo = 2;
    openvdb::Vec3d spacing{1.0, 1.0, 1.0}; ///< world size of a voxel along i, j, k
    openvdb::Vec3d origin{0.0, 0.0, 0.0};  ///< world position of voxel (0,0,0)
    /// When set, the full index-to-world map (a scanner's geometry) replaces spacing and origin.
    std::optional<io::Affine> indexToWorld;
    /// The world convention of indexToWorld (recorded in the grid's metadata).
    io::WorldFrame worldFrame = io::WorldFrame::LPS;
    std::string gridName = "density";
    /// When set, only slices [begin, end) become voxels (a slab of a split conversion,
    /// Slab.h; begin a multiple of 8): the pipeline reads those and the halo and band margin
    /// beyond them, and leaves the tree unfinished: background 0, dropped voxels above the
    /// band holding kInsideMark, until finishTree() completes the merged whole.
    std::optional<SliceRange> slices;
    /// Called after each slab with (slices done, slices in all); for a progress bar.
    std::function<void(int, int)> progress;

    bool keepsEverything() const {
        return lower == -std::numeric_limits<float>::infinity() &&
               upper == std::numeric_limits<float>::infinity();
    }
};

struct BuildReport {
    openvdb::Index64 activeVoxels = 0;
    openvdb::Index64 leafNodes = 0;
    openvdb::Index64 activeTiles = 0;
    std::size_t memoryBytes = 0;          ///< the tree's memory use
    std::size_t denseBytes = 0;           ///< a dense float array of the same volume
    float minValue = 0.f, maxValue = 0.f; ///< of every sample read (after mapping)
    /// The tree's background: 0 for an unfinished slab (BuildOptions::slices).
    float background = 0.f;
    double seconds = 0.0;
};

/// Marks a dropped voxel above the band in an unfinished tree (BuildOptions::slices).
inline constexpr float kInsideMark = std::numeric_limits<float>::max();

/// Completes a tree the pipeline built, given the value range of every sample of the volume:
/// voxels marked kInsideMark get @a dataMax, the background becomes min(0, @a dataMin), and
/// constant regions collapse (tools::prune). Returns the background. buildGrid() calls it on
/// whole volumes; merging the slabs of a split conversion calls it on their union, so both
/// give the same tree.
float finishTree(openvdb::FloatTree& tree, float dataMin, float dataMax);

/// Throws ParameterError(@a parameter) unless @a iso lies in the band @a build keeps: outside
/// it the surface would follow the edge of the kept region instead of the data.
void checkIsoInBand(double iso, const BuildOptions& build, const std::string& parameter);

/// The grid's transform: index (i,j,k) -> world origin + (i*sx, j*sy, k*sz). A uniform
/// spacing gives a uniform-scale map (what level-set tools require).
/// Throws scanvdb::Error unless every spacing is finite and positive.
openvdb::math::Transform::Ptr makeTransform(const openvdb::Vec3d& spacing,
                                            const openvdb::Vec3d& origin);

/// The grid's transform from a scanner's index-to-world map. An axis-aligned map with positive
/// steps gives the same map as makeTransform(); anything else (direction cosines, a mirrored
/// axis, a gantry tilt's shear) an affine map, so that nothing is resampled.
/// Throws ParameterError("indexToWorld", ...) for a non-finite or singular map.
openvdb::math::Transform::Ptr makeTransform(const io::Affine& indexToWorld);

/// Builds the grid (class fog volume, named options.gridName); with options.slices, the
/// unfinished part of those slices (@a report's value range then covers the slices read,
/// halo included). Throws scanvdb::Error naming
/// the source and slice on a read failure or a NaN/Inf sample (non-finite samples are
/// refused: a NaN would otherwise reach every filter and gradient that touches it).
openvdb::FloatGrid::Ptr buildGrid(io::VolumeSource& source, const BuildOptions& options,
                                  BuildReport* report = nullptr);

} // namespace scanvdb::volume
