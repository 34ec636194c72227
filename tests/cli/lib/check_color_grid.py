"""Checks `convert --rgb`'s grids against the colour test stack (write_color_stack.py).

Usage: check_color_grid.py FILE.vdb. Independent of scanvdb: the expected colour of each
voxel comes from the stack's own formula and the sRGB curve. Checks that `color` is a Vec3
grid saved as half float, active exactly where `density` is active, holding the decoded
sRGB colour there (within half precision) and (0, 0, 0) elsewhere, and that `density` is
the Rec. 709 luma of the stored colour.
"""
import os
import sys

import numpy as np
import pyopenvdb as vdb

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import write_color_stack as stack  # noqa: E402

path = sys.argv[1]
failures = 0


def check(name, ok):
    global failures
    print(("ok: " if ok else "FAIL: ") + name)
    failures += not ok


def decode(v):
    v = v / 255.0
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


density, color = vdb.read(path, "density"), vdb.read(path, "color")
check("color is a Vec3 float grid", color.valueTypeName == "vec3s")
check("color is saved as half float", color.saveFloatAsHalf)
shape = (stack.NX, stack.NY, stack.NZ)
mark = -3.0e38
d = np.zeros(shape, np.float32)
density.copyToArray(d)
m = density.deepCopy()
m.mapOff(lambda x: mark)
dm = np.zeros(shape, np.float32)
m.copyToArray(dm)
c = np.zeros(shape + (3,), np.float32)
color.copyToArray(c)
cm_grid = color.deepCopy()
cm_grid.mapOff(lambda x: (mark, mark, mark))
cm = np.zeros(shape + (3,), np.float32)
cm_grid.copyToArray(cm)
d_on, c_on = dm != mark, cm[..., 0] != mark
check(f"density has active voxels ({int(d_on.sum())}) and not everywhere", 0 < d_on.sum() < d_on.size)
check("color is active exactly where density is", np.array_equal(d_on, c_on) and
      color.activeVoxelCount() == density.activeVoxelCount())
worst_c = worst_d = 0.0
for i, j, k in zip(*np.nonzero(d_on)):
    s = stack.rgb(i, j, k)
    want = np.array([decode(v) for v in s])
    worst_c = max(worst_c, float(np.abs(c[i, j, k] - want).max()))
    luma = (0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2]) / 255.0
    worst_d = max(worst_d, abs(float(d[i, j, k]) - luma))
print(f"measure: worst colour error {worst_c:.2e}, worst density error {worst_d:.2e}")
check("colour is the decoded sRGB of the slices (half precision: <= 2e-3)", worst_c <= 2e-3)
check("density is the luma of the slices (<= 1e-6)", worst_d <= 1e-6)
check("inactive colour is black", float(np.abs(c[~c_on]).max(initial=0.0)) == 0.0)
sys.exit(1 if failures else 0)
