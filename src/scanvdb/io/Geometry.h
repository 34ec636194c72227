#pragma once

/// @file Geometry.h
/// @brief Where a scan's voxels lie in the patient: the index-to-world affine of a scan.
///
/// Scanner formats carry their own geometry: direction cosines, voxel spacing and the position
/// of the first voxel. Together they form an affine map from index (i, j, k) to world (x, y, z)
/// in millimetres, which a grid keeps as its transform: a rotated or sheared scan stays rotated
/// or sheared and nothing is resampled. Readers always deliver the map in DICOM's patient
/// frame, LPS (+x towards the patient's left, +y towards the back, +z towards the head);
/// NIfTI's RAS (+x right, +y front) is the same map with x and y negated.

#include <scanvdb/core/NameTable.h>

#include <array>
#include <string>

namespace scanvdb::io {

/// The world convention a grid is written in.
enum class WorldFrame { LPS, RAS };

inline constexpr core::NameTable<WorldFrame, 2> kWorldFrameNames{
    "worldFrame", "world frame", {{{WorldFrame::LPS, "LPS"}, {WorldFrame::RAS, "RAS"}}}};

/// world = M * (i, j, k, 1), M a row-major 4x4 (column-vector convention: column c of the
/// upper 3x3 is the world step of one voxel along index axis c, the last column is the world
/// position of voxel (0, 0, 0)). The last row is (0, 0, 0, 1).
using Affine = std::array<double, 16>;

/// The map of an axis-aligned grid: voxel size (sx, sy, sz), voxel (0,0,0) at origin.
Affine axisAlignedAffine(const std::array<double, 3>& spacing, const std::array<double, 3>& origin);

/// The same map seen in another frame: LPS and RAS differ by negating world x and y.
Affine convertFrame(const Affine& lps, WorldFrame frame);

/// world = M * (i, j, k, 1).
std::array<double, 3> applyAffine(const Affine& m, const std::array<double, 3>& ijk);

/// The length of column c of the upper 3x3: the voxel size along index axis c.
double axisSpacing(const Affine& m, int c);

/// The determinant of the upper 3x3 (negative for a mirrored, "radiological", storage).
double linearDeterminant(const Affine& m);

/// What makes @a m unusable as a grid's transform ("is not finite", "is singular or not
/// affine"), or "" when it is usable: the one test of it. A reader calls it to refuse the map
/// in a line that names its file; the grid builder (volume::makeTransform) calls it too.
std::string affineProblem(const Affine& m);

} // namespace scanvdb::io
