"""Headless Blender check of a CT converted from DICOM (run by tests/cli/blender_ct.sh).

blender -b --factory-startup --python check_scan_import.py -- VDB INFO.json EXPECT.json

1. the .vdb imports (bpy.ops.object.volume_import) and Blender's volume box, in its world,
   is the scan's box in patient millimetres: it agrees with `scanvdb info --json`'s world box
   within one 8^3 leaf per side and its size is pydicom's (columns x rows x slices times the
   spacing, EXPECT.json);
2. Blender's own Volume to Mesh at the bone iso-value lands within a voxel of that
   iso-surface of the grid sampled with pyopenvdb at the same coordinates (and not on its
   mirror image): Blender's world is the grid's world, which
   the DICOM test checks against pydicom's patient coordinates (LPS: face towards -Y).
Prints one "measure: ..." line per number and exits non-zero on any failure.
"""

import json
import sys

import bpy
import numpy as np
import pyopenvdb as vdb
from mathutils import Vector

argv = sys.argv[sys.argv.index("--") + 1:]
vdb_path, info_path, expect_path = argv
info = json.load(open(info_path))
expect = json.load(open(expect_path))
failures = []


def check(name, ok, detail=""):
    print(("ok: " if ok else "FAIL: ") + name + (" (" + detail + ")" if detail else ""))
    if not ok:
        failures.append(name)


for o in list(bpy.data.objects):
    bpy.data.objects.remove(o, do_unlink=True)
bpy.ops.object.volume_import(filepath=vdb_path)
volume = bpy.context.active_object
check("volume imported", volume is not None and volume.type == "VOLUME")
volume.data.grids.load()
bpy.context.view_layer.update()

corners = np.array([list(volume.matrix_world @ Vector(c)) for c in volume.bound_box])
lo, hi = corners.min(axis=0), corners.max(axis=0)
grid_info = next(g for g in info["grids"] if g["name"] == "density")
wb = np.array(grid_info["world_bbox"])
leaf = 8 * np.array(grid_info["voxel_size"])
print("measure: blender box %s .. %s, scanvdb world box %s .. %s" % (lo, hi, wb[0], wb[1]))
check("blender box matches the grid's world box within a leaf",
      bool(np.all(np.abs(lo - wb[0]) <= leaf + 1e-3) and np.all(np.abs(hi - wb[1]) <= leaf + 1e-3)))
size = np.array(expect["size_mm"])
print("measure: blender box size %s mm, pydicom %s mm" % (hi - lo, size))
check("blender box size is the scan's size in mm", bool(np.all(np.abs((hi - lo) - size) <= leaf + 1e-3)))

iso = expect["iso"]
v2m = bpy.data.objects.new("v2m", bpy.data.meshes.new("v2m"))
bpy.context.scene.collection.objects.link(v2m)
mod = v2m.modifiers.new("iso", "VOLUME_TO_MESH")
mod.object = volume
mod.grid_name = "density"
mod.threshold = iso
mod.resolution_mode = "GRID"
depsgraph = bpy.context.evaluated_depsgraph_get()
mesh = v2m.evaluated_get(depsgraph).to_mesh()
pts = np.array([list(v2m.matrix_world @ v.co) for v in mesh.vertices])
check("volume to mesh made vertices", len(pts) > 1000, "%d vertices" % len(pts))
grid = vdb.read(vdb_path, "density")
acc = grid.getConstAccessor()
xf = grid.transform
rng = np.random.default_rng(5)
sample = pts[rng.choice(len(pts), size=min(3000, len(pts)), replace=False)]


def straddles(p):
    """True when the 3x3x3 voxels around the point hold values on both sides of iso: the
    grid's iso-surface passes within a voxel of it."""
    c = np.round(np.array(xf.worldToIndex(tuple(p)))).astype(int)
    vals = [acc.getValue((int(c[0] + dx), int(c[1] + dy), int(c[2] + dz)))
            for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]
    return min(vals) <= iso <= max(vals)


near = np.mean([straddles(p) for p in sample])
# The same test with the grid mirrored left-right: Blender's surface must not fit it.
mirror = np.mean([straddles(p * np.array([-1.0, 1.0, 1.0]) + np.array([lo[0] + hi[0], 0.0, 0.0])) for p in sample])
print("measure: Blender vertices within a voxel of the grid's %g crossing: %.4f (mirrored: %.4f)" % (iso, near, mirror))
check("blender's bone surface lies on the grid's (99% within a voxel)", near >= 0.99)
check("and not on its mirror image (the left-right test can fail)", mirror < 0.9)
sys.exit(1 if failures else 0)
