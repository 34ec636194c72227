"""Exit 0 when two .vdb files hold the same float grid voxel for voxel.

Usage: same_grid.py A.vdb B.vdb [GRID]. Compares, with pyopenvdb (an implementation apart
from scanvdb's), every voxel of the union of both active bounding boxes grown by one leaf:
the value (exactly) and the active state (inactive values marked); then the background, the transform, the grid class
and every metadata entry but OpenVDB's per-file statistics. Prints the first difference.
"""
import sys

import numpy as np
import pyopenvdb as vdb

a_path, b_path = sys.argv[1], sys.argv[2]
name = sys.argv[3] if len(sys.argv) > 3 else "density"
a, b = vdb.read(a_path, name), vdb.read(b_path, name)


def fail(why):
    print(f"{a_path} and {b_path} differ: {why}")
    sys.exit(1)


if a.background != b.background:
    fail(f"background {a.background} vs {b.background}")
if a.activeVoxelCount() != b.activeVoxelCount():
    fail(f"active voxels {a.activeVoxelCount()} vs {b.activeVoxelCount()}")
if a.transform.indexToWorld((1, 2, 3)) != b.transform.indexToWorld((1, 2, 3)) or \
        a.transform.voxelSize() != b.transform.voxelSize():
    fail("transforms")
ma = {k: v for k, v in a.metadata.items() if not k.startswith("file_")}
mb = {k: v for k, v in b.metadata.items() if not k.startswith("file_")}
if ma != mb:
    keys = sorted(k for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
    fail(f"metadata {keys}")
lo_a, hi_a = a.evalActiveVoxelBoundingBox()
lo_b, hi_b = b.evalActiveVoxelBoundingBox()
lo = np.minimum(lo_a, lo_b) - 8
hi = np.maximum(hi_a, hi_b) + 8
shape = tuple(int(x) for x in hi - lo + 1)
va, vb = np.zeros(shape, np.float32), np.zeros(shape, np.float32)
a.copyToArray(va, ijk=tuple(int(x) for x in lo))
b.copyToArray(vb, ijk=tuple(int(x) for x in lo))
if not np.array_equal(va, vb):
    i = tuple(int(x) for x in np.argwhere(va != vb)[0])
    fail(f"value at index {tuple(int(x) for x in lo + i)}: {va[i]} vs {vb[i]}")


# Active states: every inactive value (tiles and voxels) becomes a value no voxel holds.
mark = -3.0e38
for g, v in ((a, va), (b, vb)):
    m = g.deepCopy()
    m.mapOff(lambda x: mark)
    v[...] = 0
    m.copyToArray(v, ijk=tuple(int(x) for x in lo))
if not np.array_equal(va == mark, vb == mark):
    i = tuple(int(x) for x in np.argwhere((va == mark) != (vb == mark))[0])
    fail(f"active state at index {tuple(int(x) for x in lo + i)}")
print(f"same grid '{name}': {a.activeVoxelCount()} active voxels")
