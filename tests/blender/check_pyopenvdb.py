"""python3-openvdb (pyopenvdb) reads what `scanvdb convert` writes and sees what `scanvdb info`
reports (run by tests/cli/blender_interchange.sh with Debian's /usr/bin/python3).

check_pyopenvdb.py FILE.vdb INFO.json ISO

Per grid: type, class, active voxel count, index box, value range (scalars), voxel size, the
half-float flag and every metadata string. Then the meaning of the interchange grids, sampled at
every 7th active voxel of the density: the level set `surface` is negative where the density is
above ISO and positive below it (where both are clear of the surface by half its band), and the
`normal` grid holds unit (or zero) vectors of vector type "covariant normalize".
"""

import json
import sys

import pyopenvdb as vdb

path, info_path, iso = sys.argv[1], sys.argv[2], float(sys.argv[3])
info = json.load(open(info_path))
failures = []


def close(a, b):
    """Equal lengths and values equal to the 6 significant digits `info` prints them with."""
    return len(a) == len(b) and all(abs(x - y) <= 1e-5 * max(1.0, abs(x)) for x, y in zip(a, b))


def check(name, ok, detail=""):
    print(("ok: " if ok else "FAIL: ") + name + (" (" + str(detail) + ")" if detail != "" else ""))
    if not ok:
        failures.append(name)


grids, file_meta = vdb.readAll(path)
by_name = {g.name: g for g in grids}
check("same grid names", sorted(by_name) == sorted(g["name"] for g in info["grids"]), sorted(by_name))
for gi in info["grids"]:
    g = by_name.get(gi["name"])
    if g is None:
        continue
    n = gi["name"]
    check(n + " type", g.valueTypeName == gi["type"], g.valueTypeName)
    check(n + " class", g.gridClass == gi["class"], g.gridClass)
    check(n + " active voxels", g.activeVoxelCount() == gi["active_voxels"], g.activeVoxelCount())
    bb = g.evalActiveVoxelBoundingBox()
    check(n + " index box", [list(bb[0]), list(bb[1])] == gi["index_bbox"], bb)
    vs = g.transform.voxelSize()
    check(n + " voxel size", all(abs(vs[a] - gi["voxel_size"][a]) <= 1e-9 for a in range(3)), vs)
    check(n + " half flag", bool(g.saveFloatAsHalf) == gi["save_float_as_half"])
    if "value_range" in gi:
        lo, hi = g.evalMinMax()
        check(n + " value range", abs(lo - gi["value_range"][0]) <= 1e-6 and
              abs(hi - gi["value_range"][1]) <= 1e-6, (lo, hi))
    for key, value in gi["metadata"].items():
        if key.startswith("file_") or key in ("class", "name", "vector_type", "is_local_space",
                                               "is_saved_as_half_float", "value_type"):
            continue
        mine = g.metadata.get(key)
        ok = mine is not None and (str(mine) == value or
                                   (isinstance(mine, (tuple, list)) and
                                    close([float(x) for x in mine],
                                          [float(x) for x in value.strip("[]").split(",")])) or
                                   (isinstance(mine, float) and abs(mine - float(value)) <= 1e-6 * max(1, abs(mine))))
        if not ok:
            check(n + " metadata " + key, False, (mine, value))
    print("ok: %s: compared %d metadata items" % (n, len(gi["metadata"])))

density = by_name["density"]
surface = by_name.get("surface")
normal = by_name.get("normal")
dacc = density.getConstAccessor()
wrong_sign = tested = 0
bad_normals = normals_seen = 0
sacc = surface.getConstAccessor() if surface else None
nacc = normal.getConstAccessor() if normal else None
half_band = surface.background * 0.5 if surface else 0.0
for count, item in enumerate(density.citerOnValues()):
    if count % 7 or item["count"] != 1:
        continue
    ijk = item["min"]
    d = item["value"]
    world = density.transform.indexToWorld(ijk)
    if sacc is not None:
        sijk = tuple(int(round(c)) for c in surface.transform.worldToIndex(world))
        phi, active = sacc.probeValue(sijk)
        if active and abs(phi) > half_band:
            tested += 1
            wrong_sign += (phi < 0) != (d > iso)
    if nacc is not None:
        v = nacc.getValue(ijk)
        length = (v[0] ** 2 + v[1] ** 2 + v[2] ** 2) ** 0.5
        normals_seen += 1
        bad_normals += not (abs(length - 1.0) <= 1e-5 or length == 0.0)
if surface is not None:
    print("measure: level-set sign tested at %d voxels, %d wrong" % (tested, wrong_sign))
    check("surface is negative inside (density > iso)", tested > 100 and wrong_sign == 0)
if normal is not None:
    print("measure: %d normals read, %d neither unit nor zero" % (normals_seen, bad_normals))
    check("normals are unit vectors", normals_seen > 100 and bad_normals == 0)
    check("normal vector type", normal.vectorType == "covariant normalize", normal.vectorType)
print("pyopenvdb check: %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
