#pragma once

/// @file NoiseEstimate.h
/// @brief How noisy a grid's values are: a robust estimate of the standard deviation of white
/// noise on them, which decides how much a normal operator may amplify.

#include <openvdb/openvdb.h>

namespace scanvdb::volume {

/// Estimated standard deviation of additive white noise on @a grid's active voxels, in the
/// grid's value units: the median absolute fourth difference (1, -4, 6, -4, 1) along the
/// three index axes over runs of five active voxels of one leaf, divided by 0.6745 sqrt(70)
/// (a fourth difference of white noise of deviation s has deviation s sqrt(70); the median of
/// its absolute value is 0.6745 times that). A fourth difference is zero on any cubic, so a
/// smooth field reads as nearly noise-free however it curves, while a median ignores the
/// few runs that cross an edge. Runs whose five values are all equal (a flat fill) say
/// nothing about noise and are left out. At most about a quarter of a million runs are read, from
/// leaves spread evenly over the grid, so the cost does not grow with the grid beyond a walk of its
/// leaves. 0 for a grid without such runs.
double estimateNoise(const openvdb::FloatGrid& grid);

} // namespace scanvdb::volume
