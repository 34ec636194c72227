#pragma once

/// @file NoiseEstimate.h
/// @brief How noisy a grid's values are: a robust estimate of the standard deviation of white
/// noise on them, which decides how much a normal operator may amplify.

#include <openvdb/openvdb.h>

namespace scanvdb::volume {

/// Estimated standard deviation of additive white noise on @a grid's active voxels, in the
/// grid's value units: the median absolute fourth difference (1, -4, 6, -4, 1) over runs of
/// five active voxels of one leaf, divided by 0.6745 sqrt(70) (a fourth difference of white
/// noise of deviation s has deviation s sqrt(70); the median of its absolute value is 0.6745
/// times that), taken along each index axis and the least of the three kept.
///
/// A fourth difference is zero on any cubic, so a smooth field reads as nearly noise-free
/// however it curves, and a median ignores the few runs that cross an edge. The least axis is
/// kept because white noise reads the same along all three, while a signal fine enough for a
/// fourth difference to see (a few samples per period, as Marschner-Lobb's) rarely varies that
/// fast along all three; pooling the axes read such a signal as noise. The cost of that choice:
/// noise that varies along one axis only (slice-to-slice offsets, say) reads low.
///
/// Runs whose five values are all equal (a flat fill) say nothing about noise and are left
/// out, as is an axis with under a quarter of the most runs any axis has. About a quarter of a
/// million runs at most are read, from leaves scattered over the grid (chosen by their place,
/// so that a scan stored mirrored along an axis reads the same leaves), so the cost does not
/// grow with the grid beyond a walk of its leaves. 0 for a grid without such runs.
double estimateNoise(const openvdb::FloatGrid& grid);

} // namespace scanvdb::volume
