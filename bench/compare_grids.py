#!/usr/bin/python3
"""Whether two .vdb files hold the same grid GRID voxel for voxel: the same active voxel count
and bounding box, and equal values over that box, read in 16-slice slabs (pyopenvdb's
copyToArray) so that a large grid need not be held whole. Exit 0 when equal, 1 otherwise.

Usage: bench/compare_grids.py A.vdb B.vdb GRID   (e.g. color, density)
"""
import sys

import numpy as np
import pyopenvdb as vdb


def main():
    path_a, path_b, name = sys.argv[1:4]
    a, b = vdb.read(path_a, name), vdb.read(path_b, name)
    box_a, box_b = a.evalActiveVoxelBoundingBox(), b.evalActiveVoxelBoundingBox()
    print("active", a.activeVoxelCount(), b.activeVoxelCount(), "bbox", box_a, box_b)
    if a.activeVoxelCount() != b.activeVoxelCount() or box_a != box_b:
        return 1
    (x0, y0, z0), (x1, y1, z1) = box_a
    components = len(a.background) if isinstance(a.background, tuple) else 0
    differing = 0
    for z in range(z0, z1 + 1, 16):
        shape = (x1 - x0 + 1, y1 - y0 + 1, min(16, z1 + 1 - z)) + ((components,) if components else ())
        slab_a, slab_b = np.zeros(shape, np.float32), np.zeros(shape, np.float32)
        a.copyToArray(slab_a, ijk=(x0, y0, z))
        b.copyToArray(slab_b, ijk=(x0, y0, z))
        differing += int(np.count_nonzero(slab_a != slab_b))
    print("differing samples", differing)
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
