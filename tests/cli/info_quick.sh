#!/usr/bin/env bash
# `info --quick` (the default for files over 256 MiB) reads a .vdb's structure only: it reports
# the same active voxel count and box as pyopenvdb's own full read of the file, says what it
# verified, and prints no value range (that needs the voxels); `info` of the small file reads
# every voxel and says the checksum was verified; --quick and --full together are refused.
set -uo pipefail
exe=$1
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
"$py" -c 'import pyopenvdb' || { echo "FAIL: pyopenvdb missing (scripts/setup.sh installs python3-openvdb)"; exit 1; }
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"

"$exe" convert "$den" --levelset 0.3 --normals -o "$tmp/head.vdb" >/dev/null || { echo "FAIL: convert"; exit 1; }
"$exe" info --quick --json "$tmp/head.vdb" >"$tmp/quick.json" || { echo "FAIL: info --quick"; exit 1; }
"$exe" info --json "$tmp/head.vdb" >"$tmp/full.json" || { echo "FAIL: info"; exit 1; }

"$py" - "$tmp/head.vdb" "$tmp/quick.json" "$tmp/full.json" <<'PY'
import json, sys, pyopenvdb as vdb
quick = json.load(open(sys.argv[2]))
full = json.load(open(sys.argv[3]))
grids = vdb.readAll(sys.argv[1])[0]
ok = len(grids) == len(quick["grids"]) == len(full["grids"]) >= 2
for g, q in zip(grids, quick["grids"]):
    lo, hi = g.evalActiveVoxelBoundingBox()
    same = (q["name"] == g.name and q["active_voxels"] == g.activeVoxelCount()
            and q["index_bbox"] == [list(lo), list(hi)] and "value_range" not in q)
    print(("ok: " if same else "FAIL: ") + "grid " + g.name + " as pyopenvdb reads it")
    ok = ok and same
ok = ok and quick["verified"].startswith("structure only")
ok = ok and full["verified"] == "every byte, and the checksum scanvdb wrote"
ok = ok and "value_range" in full["grids"][0]
sys.exit(0 if ok else 1)
PY
check "quick outline matches pyopenvdb; full read verifies the checksum" test $? -eq 0

"$exe" info --quick --full "$tmp/head.vdb" >/dev/null 2>"$tmp/err"
check "--quick with --full is refused" test $? -ne 0
"$exe" info --quick "$tmp/head.vdb" >"$tmp/quick.txt"
check "text output says what was verified" grep -q "^verified: structure only" "$tmp/quick.txt"
exit $fail
