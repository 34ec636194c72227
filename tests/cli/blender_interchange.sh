#!/usr/bin/env bash
# scanvdb's files in the tools users bring scans into: the MRI head, converted with non-cubic
# voxels and an offset origin plus every interchange output, is read by python3-openvdb
# (tests/blender/check_pyopenvdb.py) and imported and rendered by headless Blender
# (tests/blender/check_interchange.py), whose Cycles coverage must match `scanvdb render`.
# Fails when Blender, python3-openvdb, nanovdb_validate or the MRI sample is missing:
# scripts/setup.sh installs them all, and a check that did not run must not pass.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/.." && pwd)
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3 # Debian's python: python3-openvdb installs there, not in other pythons
if [ ! -f "$den" ]; then echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
iso=0.3
"$exe" convert "$den" --spacing 0.9,0.9,1.4 --origin -50,-60,-30 --levelset $iso --normals \
  --mesh "$tmp/head.obj" --nanovdb "$tmp/head.nvdb" -o "$tmp/head.vdb" >"$tmp/convert.log" ||
  { cat "$tmp/convert.log"; echo "FAIL: convert"; exit 1; }
"$exe" convert "$den" --spacing 0.9,0.9,1.4 --origin -50,-60,-30 --mesh-iso $iso \
  --mesh "$tmp/head.ply" -o "$tmp/plain.vdb" >/dev/null || { echo "FAIL: convert ply"; exit 1; }
"$exe" info "$tmp/head.vdb" --json >"$tmp/info.json" || { echo "FAIL: info"; exit 1; }

if command -v nanovdb_validate >/dev/null; then
  if nanovdb_validate "$tmp/head.nvdb" >"$tmp/validate.log" 2>&1; then echo "ok: nanovdb_validate"
  else cat "$tmp/validate.log"; echo "FAIL: nanovdb_validate"; fail=1; fi
else
  echo "FAIL: nanovdb_validate missing (scripts/setup.sh installs libnanovdb-tools)"; fail=1
fi

if "$py" -c "import pyopenvdb" 2>/dev/null; then
  "$py" "$here/blender/check_pyopenvdb.py" "$tmp/head.vdb" "$tmp/info.json" $iso || fail=1
else
  echo "FAIL: python3-openvdb missing (scripts/setup.sh installs it)"; fail=1
fi

if ! command -v blender >/dev/null; then
  echo "FAIL: blender missing: the Blender import and render checks did not run (scripts/setup.sh installs blender)"
  exit 1
fi
# One oblique orthographic view, the same in scanvdb and in Blender.
eye=-150,-250,160 lookat=7,5,28 up=0,0,1 frame=170 size=128
"$exe" render "$tmp/head.vdb" --mode iso --iso $iso --camera ortho --eye $eye --lookat $lookat \
  --up $up --frame $frame --size ${size}x${size} -o "$tmp/ref.png" || { echo "FAIL: render"; exit 1; }
cat >"$tmp/args.json" <<JSON
{"vdb": "$tmp/head.vdb", "obj": "$tmp/head.obj", "ply": "$tmp/head.ply", "info": "$tmp/info.json",
 "iso": $iso, "ref": "$tmp/ref.png", "size": $size, "frame": $frame,
 "eye": [$eye], "lookat": [$lookat], "up": [$up], "outdir": "$tmp"}
JSON
blender -b --factory-startup --python-exit-code 1 --python "$here/blender/check_interchange.py" \
  -- "$tmp/args.json" >"$tmp/blender.log" 2>&1
rc=$?
grep -E '^(ok|FAIL|measure|skip)' "$tmp/blender.log"
if [ $rc -ne 0 ]; then
  echo "FAIL: blender check (rc=$rc)"; tail -20 "$tmp/blender.log"; fail=1
fi
exit $fail
