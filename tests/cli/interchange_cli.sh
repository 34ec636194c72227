#!/usr/bin/env bash
# The interchange options of `scanvdb convert` and what `render` and `info` make of such files:
# several grids, a vector grid, half floats, a level set traced directly, a rotated (--up y)
# transform; and the bad inputs: option misuse, a VDB without a float grid, a corrupt or a
# truncated VDB, a frustum transform (one clear stderr line, non-zero exit, no output).
set -uo pipefail
exe=$1
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3 # Debian's python: python3-openvdb installs there
if [ ! -f "$den" ]; then echo "skip: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 0; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/outdir"
fail=0
check() { # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then echo "ok: $name"; else echo "FAIL: $name"; fail=1; fi
}
# expect_error NAME NEEDLE -- ARGS...: non-zero exit, one stderr line holding NEEDLE, and
# nothing written to $tmp/outdir.
expect_error() {
  local name=$1 needle=$2; shift 3
  "$exe" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$? lines
  lines=$(wc -l <"$tmp/stderr")
  if [ $rc -ne 0 ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$tmp/stderr" &&
     [ -z "$(ls -A "$tmp/outdir")" ]; then
    echo "ok: $name"
  else
    echo "FAIL: $name (rc=$rc, $lines stderr lines)"; cat "$tmp/stderr"; ls -A "$tmp/outdir"; fail=1
    rm -f "$tmp/outdir"/*
  fi
}
# expect_usage_error NAME NEEDLE -- ARGS...: CLI11's validators: non-zero exit, NEEDLE on stderr
# (CLI11 adds a "Run with --help" line).
expect_usage_error() {
  local name=$1 needle=$2; shift 3
  if ! "$exe" "$@" >"$tmp/stdout" 2>"$tmp/stderr" && grep -qF -- "$needle" "$tmp/stderr" &&
     [ -z "$(ls -A "$tmp/outdir")" ]; then echo "ok: $name"
  else echo "FAIL: $name"; cat "$tmp/stderr"; fail=1; fi
}
hits() { sed -n 's/.*"hits":\([0-9]*\).*/\1/p' "$1"; }
o=$tmp/outdir

# Option misuse, refused before any output is written.
expect_error "mesh without an iso" "needs an iso-value" -- convert "$den" --mesh "$o/m.obj" -o "$o/a.vdb"
expect_error "mesh-iso without mesh" "only applies with --mesh" -- convert "$den" --mesh-iso 0.3 -o "$o/a.vdb"
expect_error "unknown mesh format" "use .obj or .ply" -- convert "$den" --mesh-iso 0.3 --mesh "$o/m.stl" -o "$o/a.vdb"
expect_error "level set below the kept band" "outside the kept band" -- convert "$den" --levelset 0.01 -o "$o/a.vdb"
expect_usage_error "adaptivity out of range" "adaptivity" -- convert "$den" --mesh-iso 0.3 --adaptivity 2 --mesh "$o/m.obj" -o "$o/a.vdb"
expect_usage_error "bad up axis" "--up" -- convert "$den" --up x -o "$o/a.vdb"
touch "$tmp/exists.obj"
expect_error "existing mesh without --force" "already exists" -- convert "$den" --mesh-iso 0.3 --mesh "$tmp/exists.obj" -o "$o/a.vdb"

# Several grids, half floats, a level set rendered directly.
"$exe" convert "$den" --levelset 0.3 --normals --half -o "$tmp/h.vdb" >/dev/null
"$exe" info "$tmp/h.vdb" --json >"$tmp/h.json"
check "density, normal and surface grids" "$py" -c "import json,sys; sys.exit(sorted(g['name'] for g in json.load(open('$tmp/h.json'))['grids']) != ['density', 'normal', 'surface'])"
check "surface is a level set" grep -q '"class": "level set"' "$tmp/h.json"
check "saved as half" grep -q '"save_float_as_half": true' "$tmp/h.json"
cam=(--mode iso --camera ortho --eye 64,-200,42 --lookat 64,72,42 --up 0,0,1 --frame 140 --size 128x128 --stats)
"$exe" render "$tmp/h.vdb" --grid surface -o "$tmp/ls.png" "${cam[@]}" 2>"$tmp/ls.stats"
"$exe" render "$tmp/h.vdb" --iso 0.3 --levelset -o "$tmp/rb.png" "${cam[@]}" 2>"$tmp/rb.stats"
"$exe" render "$tmp/h.vdb" --iso 0.3 -o "$tmp/d.png" "${cam[@]}" 2>"$tmp/d.stats"
ls_hits=$(hits "$tmp/ls.stats") rb_hits=$(hits "$tmp/rb.stats") d_hits=$(hits "$tmp/d.stats")
echo "measure: hits: surface grid traced directly $ls_hits, density rebuilt as level set $rb_hits, density iso $d_hits"
check "surface grid hits what the renderer's own rebuild hits (within 1%)" \
  "$py" -c "import sys; a,b=$ls_hits,$rb_hits; sys.exit(not (a > 1000 and abs(a-b) <= 0.01*b))"
check "surface grid hits what the density iso render hits (within 10%)" \
  "$py" -c "import sys; a,b=$ls_hits,$d_hits; sys.exit(not (a > 1000 and abs(a-b) <= 0.1*b))"
expect_error "render a vector grid" "not a float grid" -- render "$tmp/h.vdb" --grid normal -o "$o/n.png"
check "level-set iso outside its band warns" bash -c "'$exe' render '$tmp/h.vdb' --grid surface --iso 5 -o '$tmp/e.png' 2>&1 | grep -q 'outside the grid'"

# --up y: the world turned (x, y, z) -> (x, z, -y); info and render follow the rotation.
"$exe" convert "$den" --up y -o "$tmp/y.vdb" >/dev/null
"$exe" info "$tmp/y.vdb" --json >"$tmp/y.json"
"$exe" info "$tmp/h.vdb" --json >"$tmp/z.json"
check "up y turns the world box" "$py" - "$tmp/z.json" "$tmp/y.json" <<'PY'
import json, sys
z = next(g for g in json.load(open(sys.argv[1]))["grids"] if g["name"] == "density")["world_bbox"]
y = next(g for g in json.load(open(sys.argv[2]))["grids"] if g["name"] == "density")["world_bbox"]
want = [[z[0][0], z[0][2], -z[1][1]], [z[1][0], z[1][2], -z[0][1]]]
sys.exit(not all(abs(y[i][a] - want[i][a]) < 1e-6 for i in range(2) for a in range(3)))
PY
"$exe" render "$tmp/y.vdb" --iso 0.3 -o "$tmp/yd.png" --mode iso --camera ortho --eye 64,42,200 \
  --lookat 64,42,-72 --up 0,1,0 --frame 140 --size 128x128 --stats 2>"$tmp/y.stats"
y_hits=$(hits "$tmp/y.stats")
echo "measure: hits of the same view in the turned world: $y_hits (unturned $d_hits)"
check "turned world renders the same view" \
  "$py" -c "import sys; a,b=$y_hits,$d_hits; sys.exit(not abs(a-b) <= 0.01*b)"

# Bad VDB files.
head -c 60000 "$tmp/h.vdb" >"$tmp/truncated.vdb"
# A damaged grid table: the first grid's type name garbled. (Random bytes inside compressed
# leaf data are not detectable: VDB files carry no checksums, and OpenVDB 10.0.1 can crash on
# them; see docs/INTERCHANGE.md.)
"$py" -c "import sys; d=open(sys.argv[1],'rb').read(); open(sys.argv[2],'wb').write(d.replace(b'Tree_float_5_4_3', b'Tree_flaot_5_4_3', 1))" "$tmp/h.vdb" "$tmp/corrupt.vdb"
expect_error "render a truncated VDB" "truncated.vdb" -- render "$tmp/truncated.vdb" -o "$o/t.png"
expect_error "info on a truncated VDB" "truncated.vdb" -- info "$tmp/truncated.vdb"
expect_error "render a corrupt VDB" "corrupt.vdb" -- render "$tmp/corrupt.vdb" -o "$o/t.png"
if "$py" -c "import pyopenvdb" 2>/dev/null; then
  "$py" - "$tmp" <<'PY'
import sys, pyopenvdb as vdb
d = sys.argv[1]
v = vdb.Vec3SGrid(); v.name = "velocity"; v.fill((0, 0, 0), (7, 7, 7), (1, 0, 0))
vdb.write(d + "/vec3only.vdb", grids=[v])
f = vdb.FloatGrid(); f.name = "density"; f.fill((0, 0, 0), (15, 15, 15), 1.0)
f.transform = vdb.createFrustumTransform((0, 0, 0), (16, 16, 16), 0.5, 10.0, 1.0)
vdb.write(d + "/frustum.vdb", grids=[f])
PY
  expect_error "render a VDB without a float grid" "has no float grid (grids: velocity (vec3s))" -- render "$tmp/vec3only.vdb" -o "$o/t.png"
  check "info lists a vector grid" bash -c "'$exe' info '$tmp/vec3only.vdb' | grep -q 'vec3s'"
  expect_error "render a frustum transform" "frustum.vdb" -- render "$tmp/frustum.vdb" -o "$o/t.png"
  expect_error "render a frustum transform names the map" "frustum" -- render "$tmp/frustum.vdb" -o "$o/t.png"
else
  echo "skip: python3-openvdb missing: no vector-only or frustum file to test (scripts/setup.sh installs it)"
fi
exit $fail
