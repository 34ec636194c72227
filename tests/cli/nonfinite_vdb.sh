#!/usr/bin/env bash
# A NaN voxel in an input .vdb (written by another program, here pyopenvdb) is found on load:
# `info` reports how many values are not finite and where the first lies, `render` refuses the
# file with one stderr line naming it, a non-zero exit and no output (one NaN would otherwise
# turn every normal into the fallback and the head into a flat silhouette).
set -uo pipefail
exe=$1
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
"$py" -c 'import pyopenvdb' || { echo "FAIL: pyopenvdb missing (scripts/setup.sh installs python3-openvdb)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then echo "ok: $name"; else echo "FAIL: $name"; fail=1; fi
}

"$exe" convert "$den" -o "$tmp/head.vdb" >/dev/null || { echo "FAIL: convert"; exit 1; }
# One NaN voxel inside the head and one infinite voxel in the air, as pyopenvdb writes them.
"$py" - "$tmp/head.vdb" "$tmp/nan.vdb" <<'PY' || { echo "FAIL: pyopenvdb could not write the NaN file"; exit 1; }
import sys, pyopenvdb as vdb
grid = vdb.read(sys.argv[1], 'density')
acc = grid.getAccessor()
acc.setValueOn((64, 70, 40), float('nan'))
acc.setValueOn((10, 30, 5), float('inf'))
vdb.write(sys.argv[2], grids=[grid])
PY

check "the clean head renders" "$exe" render "$tmp/head.vdb" --size 64x64 -o "$tmp/clean.png"
"$exe" info "$tmp/nan.vdb" >"$tmp/info" 2>&1
check "info exits 0 on a NaN file" test $? -eq 0
check "info counts the non-finite values" grep -q 'non_finite_values: 2$' "$tmp/info"
check "info names the first one" grep -q "1 NaN and 1 infinite values, the first at voxel (10, 30, 5)" "$tmp/info"
"$exe" info "$tmp/head.vdb" >"$tmp/info-clean"
check "info of the clean head reports none" bash -c "! grep -q non_finite '$tmp/info-clean'"

"$exe" render "$tmp/nan.vdb" --size 64x64 -o "$tmp/nan.png" 2>"$tmp/err"
rc=$?
check "render refuses (exit 1)" test $rc -eq 1
check "one stderr line" test "$(wc -l <"$tmp/err")" -eq 1
check "naming the file and the NaN" grep -q "$tmp/nan.vdb: grid 'density' holds 1 NaN and 1 infinite" "$tmp/err"
check "no output" test ! -e "$tmp/nan.png"
cat "$tmp/err"
exit $fail
