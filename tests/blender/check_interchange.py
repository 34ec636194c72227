"""Headless Blender check of what `scanvdb convert` writes (run by tests/cli/blender_interchange.sh).

blender -b --factory-startup --python check_interchange.py -- ARGS.json

ARGS.json names the .vdb, .obj and .ply files, `scanvdb info --json` of the .vdb, the iso-value,
scanvdb's own iso render (a PNG) and its orthographic camera, and an output directory. Checks:
1. the .vdb imports (bpy.ops.object.volume_import) with grids density/surface (FLOAT) and normal
   (VECTOR_FLOAT);
2. Blender's volume box agrees with the info boxes within one 8^3 leaf per side;
3. the OBJ and the PLY, imported with default settings, land on the same points, inside the
   volume box, on the iso-surface: trilinear density at the vertices is within a tolerance of
   the iso-value and the level set `surface` is within a tolerance of 0 there (both sampled with
   pyopenvdb in Blender's world coordinates);
4. Cycles renders (CPU, 128x128, few samples, no denoiser) of the imported mesh and of Blender's
   own Volume to Mesh of the density grid cover what scanvdb's iso render covers: IoU >= 0.9.
Prints one "measure: ..." line per number and exits non-zero on any failure.
"""

import json
import math
import sys

import bpy
import numpy as np
import pyopenvdb as vdb
from mathutils import Matrix, Vector

args = json.load(open(sys.argv[sys.argv.index("--") + 1]))
failures = []


def check(name, ok, detail=""):
    print(("ok: " if ok else "FAIL: ") + name + (" (" + detail + ")" if detail else ""))
    if not ok:
        failures.append(name)


def measure(name, value):
    print("measure: %s = %s" % (name, value))


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)


clear_scene()
info = json.load(open(args["info"]))
grids_info = {g["name"]: g for g in info["grids"]}

# 1. Volume import and grid types.
bpy.ops.object.volume_import(filepath=args["vdb"])
volume = bpy.context.active_object
check("volume imported", volume is not None and volume.type == "VOLUME")
volume.data.grids.load()
types = {g.name: g.data_type for g in volume.data.grids}
measure("blender grids", types)
check("density grid is FLOAT", types.get("density") == "FLOAT")
check("surface grid is FLOAT", types.get("surface") == "FLOAT")
check("normal grid is VECTOR_FLOAT", types.get("normal") == "VECTOR_FLOAT")

# 2. Bounds. Blender's box is the union over the grids of their leaf-aligned active boxes
# measured between voxel centres; info's world_bbox spans the voxel cells. So Blender's box
# must hold the union of info's boxes shrunk by half a voxel, and exceed it by less than one
# leaf (8 voxels) plus half a voxel on every side.
corners = [volume.matrix_world @ Vector(c) for c in volume.bound_box]
bmin = [min(c[a] for c in corners) for a in range(3)]
bmax = [max(c[a] for c in corners) for a in range(3)]
umin = [min(g["world_bbox"][0][a] for g in info["grids"]) for a in range(3)]
umax = [max(g["world_bbox"][1][a] for g in info["grids"]) for a in range(3)]
voxel = max(max(g["voxel_size"]) for g in info["grids"])
worst_in, worst_out = 0.0, 0.0
for a in range(3):
    half = 0.5 * voxel
    # Inside: how far Blender's box falls short of info's (centres) box; outside: how far beyond.
    worst_in = max(worst_in, (bmin[a] - (umin[a] + half)), ((umax[a] - half) - bmax[a]))
    worst_out = max(worst_out, (umin[a] - bmin[a]), (bmax[a] - umax[a]))
measure("blender box", [bmin, bmax])
measure("info union box", [umin, umax])
measure("box shortfall (world units)", round(worst_in, 6))
measure("box excess (world units, one leaf = %g)" % (8 * voxel), round(worst_out, 6))
check("blender box holds the active voxels", worst_in <= 1e-3 * voxel)
check("blender box within one leaf", worst_out <= 8.5 * voxel + 1e-3)

# 3. Meshes with default import settings.
def import_points(op, path):
    before = set(bpy.data.objects)
    op(filepath=path)
    objs = [o for o in bpy.data.objects if o not in before]
    obj = objs[0]
    mw = obj.matrix_world
    pts = np.array([tuple(mw @ v.co) for v in obj.data.vertices], dtype=np.float64)
    return obj, pts


obj_mesh, obj_pts = import_points(bpy.ops.wm.obj_import, args["obj"])
ply_mesh, ply_pts = import_points(bpy.ops.import_mesh.ply, args["ply"])
measure("obj vertices", len(obj_pts))
check("obj and ply have the same vertex count", len(obj_pts) == len(ply_pts))
if len(obj_pts) == len(ply_pts) and len(obj_pts):
    d = float(np.abs(obj_pts - ply_pts).max())
    measure("obj vs ply max coordinate difference", d)
    check("obj and ply land on the same points", d <= 1e-4 * max(1.0, float(np.abs(ply_pts).max())))
mmin, mmax = obj_pts.min(axis=0), obj_pts.max(axis=0)
measure("obj mesh box", [mmin.tolist(), mmax.tolist()])
inside = all(mmin[a] >= bmin[a] - 1e-3 and mmax[a] <= bmax[a] + 1e-3 for a in range(3))
check("mesh inside the volume box", inside)

density = vdb.read(args["vdb"], "density")
surface = vdb.read(args["vdb"], "surface")


def trilinear(grid, world_pts):
    """Trilinear interpolation of @a grid at world points (linear transforms only)."""
    acc = grid.getConstAccessor()
    idx = [grid.transform.worldToIndex(tuple(p)) for p in world_pts]
    out = np.empty(len(world_pts))
    for n, (x, y, z) in enumerate(idx):
        i, j, k = math.floor(x), math.floor(y), math.floor(z)
        fx, fy, fz = x - i, y - j, z - k
        v = 0.0
        for di in (0, 1):
            for dj in (0, 1):
                for dk in (0, 1):
                    w = (fx if di else 1 - fx) * (fy if dj else 1 - fy) * (fz if dk else 1 - fz)
                    v += w * acc.getValue((i + di, j + dj, k + dk))
        out[n] = v
    return out


rng = np.random.default_rng(1)
sample = obj_pts[rng.choice(len(obj_pts), size=min(2000, len(obj_pts)), replace=False)]
iso = float(args["iso"])
derr = np.abs(trilinear(density, sample) - iso)
lerr = np.abs(trilinear(surface, sample)) / surface.transform.voxelSize()[0]
# volumeToMesh is a dual mesher: a vertex sits inside its voxel near the crossings of the cell
# edges, not on an edge, so on a noisy MRI the density there is near, not at, the iso-value.
# The bounds below are loose for that, and far below what any axis or offset error gives
# (that puts vertices at unrelated densities: errors of the order of the iso-value).
stats = lambda e: (round(float(e.mean()), 4), round(float(np.percentile(e, 95)), 4), round(float(e.max()), 4))
measure("|density(v) - iso| at %d obj vertices: mean, p95, max" % len(sample), stats(derr))
measure("|surface(v)| in voxels at the same vertices: mean, p95, max", stats(lerr))
check("obj vertices lie on the density iso-surface (mean <= 0.01, p95 <= 0.03)",
      derr.mean() <= 0.01 and np.percentile(derr, 95) <= 0.03)
check("level set is zero at the obj vertices (mean <= 0.25, p95 <= 0.5 voxel)",
      lerr.mean() <= 0.25 and np.percentile(lerr, 95) <= 0.5)

# 4. Cycles renders against scanvdb's iso render.
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 4
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 0
scene.render.film_transparent = True
scene.render.resolution_x = scene.render.resolution_y = int(args["size"])
scene.render.resolution_percentage = 100
scene.render.filter_size = 0.01
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"

cam_data = bpy.data.cameras.new("cam")
cam_data.type = "ORTHO"
cam_data.ortho_scale = float(args["frame"])
cam_data.clip_start = 0.01
cam_data.clip_end = 1e5
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
eye, look, up = (Vector(args[k]) for k in ("eye", "lookat", "up"))
fwd = (look - eye).normalized()
right = fwd.cross(up).normalized()
cup = right.cross(fwd)
rot = Matrix((right, cup, -fwd)).transposed()  # columns: camera x, y and -view direction
cam.matrix_world = Matrix.Translation(eye) @ rot.to_4x4()
scene.camera = cam

# Blender's own iso-surface of our density grid: Volume to Mesh on a mesh object.
v2m = bpy.data.objects.new("v2m", bpy.data.meshes.new("v2m"))
scene.collection.objects.link(v2m)
mod = v2m.modifiers.new("iso", "VOLUME_TO_MESH")
mod.object = volume
mod.grid_name = "density"
mod.threshold = iso
mod.resolution_mode = "GRID"


def coverage(path):
    img = bpy.data.images.load(path)
    px = np.array(img.pixels[:]).reshape(img.size[1], img.size[0], img.channels)
    return px


def render(visible, name):
    for o in (obj_mesh, ply_mesh, v2m, volume):
        o.hide_render = o is not visible
    path = args["outdir"] + "/" + name + ".png"
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return coverage(path)[..., 3] > 0.5


ref = coverage(args["ref"])
ref_mask = ref[..., :3].max(axis=2) > 0.5
measure("scanvdb iso coverage (pixels)", int(ref_mask.sum()))
for visible, name in ((obj_mesh, "blender_obj"), (v2m, "blender_volume_to_mesh")):
    mask = render(visible, name)
    inter = np.logical_and(mask, ref_mask).sum()
    union = np.logical_or(mask, ref_mask).sum()
    iou = float(inter) / float(union) if union else 0.0
    measure("IoU %s vs scanvdb iso render" % name, round(iou, 4))
    check("%s coverage overlaps scanvdb's (IoU >= 0.9)" % name, iou >= 0.9)

print("blender check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
