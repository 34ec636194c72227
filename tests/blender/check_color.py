"""Headless Blender check of `convert --rgb`: run as
    blender -b --factory-startup --python-exit-code 1 --python check_color.py -- FILE.vdb OUT.png
FILE.vdb is the colour test stack (tests/cli/lib/write_color_stack.py: a ball, red on its -x
half, blue on its +x half) converted with --rgb. Checks that Blender imports the grids
`density` (FLOAT) and `color` (VECTOR), that a Principled Volume whose Color Attribute is
`color` renders in Cycles, and that the picture shows the colours: looking along +y (world +x
to the right of the image), pixels of the left half of the ball are red (hue within 30
degrees of 0) and those of the right half blue (hue within 30 degrees of 225).
"""
import colorsys
import sys

import bpy
import numpy as np
from mathutils import Matrix, Vector

vdb_path, out_png = sys.argv[sys.argv.index("--") + 1:][:2]
failures = []


def check(name, ok):
    print(("ok: " if ok else "FAIL: ") + name)
    if not ok:
        failures.append(name)


bpy.ops.object.select_all(action="SELECT")
bpy.ops.object.delete()
bpy.ops.object.volume_import(filepath=vdb_path)
volume = bpy.context.selected_objects[0]
grids = volume.data.grids
grids.load()
types = {g.name: g.data_type for g in grids}
print("grids:", types)
check("density is a FLOAT grid", types.get("density") == "FLOAT")
check("color is a VECTOR grid", types.get("color") in ("VECTOR_FLOAT", "VECTOR_DOUBLE"))

mat = bpy.data.materials.new("scan")
mat.use_nodes = True
nodes = mat.node_tree.nodes
for n in list(nodes):
    nodes.remove(n)
out = nodes.new("ShaderNodeOutputMaterial")
pv = nodes.new("ShaderNodeVolumePrincipled")
pv.inputs["Color"].default_value = (1, 1, 1, 1)
pv.inputs["Color Attribute"].default_value = "color"
pv.inputs["Density"].default_value = 20.0
mat.node_tree.links.new(pv.outputs["Volume"], out.inputs["Volume"])
volume.data.materials.append(mat)

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16
scene.cycles.use_denoising = False
scene.render.resolution_x = scene.render.resolution_y = 64
scene.render.resolution_percentage = 100
scene.render.film_transparent = True
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"
# White light from every side: the volume scatters it in its own colour.
world = bpy.data.worlds.new("white")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 3.0
scene.world = world

corners = [volume.matrix_world @ Vector(c) for c in volume.bound_box]
lo = Vector([min(c[a] for c in corners) for a in range(3)])
hi = Vector([max(c[a] for c in corners) for a in range(3)])
centre, size = (lo + hi) / 2, hi - lo
cam_data = bpy.data.cameras.new("cam")
cam_data.type = "ORTHO"
cam_data.ortho_scale = 1.1 * max(size.x, size.z)
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
eye = centre - Vector((0, 3 * size.y + 10, 0))
fwd, up = Vector((0, 1, 0)), Vector((0, 0, 1))
right = fwd.cross(up)
cam.matrix_world = Matrix.Translation(eye) @ Matrix((right, up, -fwd)).transposed().to_4x4()
cam_data.clip_end = 10 * (size.length + 10)
scene.camera = cam
scene.render.filepath = out_png
bpy.ops.render.render(write_still=True)

img = bpy.data.images.load(out_png)
px = np.array(img.pixels[:]).reshape(img.size[1], img.size[0], 4)
h = img.size[1] // 2  # the middle row
left, right_px = px[h, 19:29, :3].mean(axis=0), px[h, 35:45, :3].mean(axis=0)
alpha = px[h, 19:45, 3].mean()
for name, rgb, hue_want in (("left (-x) half", left, 0.0), ("right (+x) half", right_px, 225.0)):
    hue, sat, val = colorsys.rgb_to_hsv(*[float(v) for v in rgb])
    hue *= 360.0
    print(f"measure: {name}: rgb {np.round(rgb, 3).tolist()}, hue {hue:.0f}, saturation {sat:.2f}")
    dist = min(abs(hue - hue_want), 360.0 - abs(hue - hue_want))
    check(f"the {name} renders in its colour (hue {hue:.0f} within 30 of {hue_want:.0f}, "
          f"saturation {sat:.2f} >= 0.3)", dist <= 30.0 and sat >= 0.3)
check(f"the ball is opaque where it is (alpha {alpha:.2f} >= 0.5)", alpha >= 0.5)
print("blender color check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
