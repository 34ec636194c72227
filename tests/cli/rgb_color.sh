#!/usr/bin/env bash
# `convert --rgb` on a colour slice stack (a ball, red on its -x half, blue on its +x half):
# the Vec3 grid `color` (half float) is active exactly where `density` (luma, or --channel)
# is and holds the slices' decoded sRGB colours (tests/cli/lib/check_color_grid.py, with
# pyopenvdb); headless Blender imports it, and a Cycles render of a Principled Volume whose
# Color Attribute is `color` shows red on the left and blue on the right
# (tests/blender/check_color.py). Inputs without colour are refused. Fails when Blender or
# pyopenvdb is missing (scripts/setup.sh installs them).
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"
py=/usr/bin/python3
$py -c 'import pyopenvdb' || { echo "FAIL: pyopenvdb missing (scripts/setup.sh installs python3-openvdb)"; exit 1; }
command -v blender >/dev/null || { echo "FAIL: blender missing (scripts/setup.sh installs it)"; exit 1; }
$py "$here/tests/cli/lib/write_color_stack.py" "$tmp/colour" || { echo "FAIL: write_color_stack.py"; exit 1; }

check "convert --rgb" bash -c "'$exe' convert '$tmp/colour' --rgb -o '$tmp/c.vdb' | grep -q \"grid 'color': RGB (linear, from sRGB)\""
check "color and density against the slices" $py "$here/tests/cli/lib/check_color_grid.py" "$tmp/c.vdb"
"$exe" convert "$tmp/colour" -o "$tmp/plain.vdb" >/dev/null
check "without --rgb there is no color grid" bash -c "! $py '$here/tests/cli/lib/check_color_grid.py' '$tmp/plain.vdb' >/dev/null 2>&1"
check "--channel r: density is the red channel (max 200/255)" bash -c \
  "'$exe' convert '$tmp/colour' --rgb --channel r -o '$tmp/r.vdb' | grep -q 'values \[0, 0.784314\]'"
blender -b --factory-startup --python-exit-code 1 --python "$here/tests/blender/check_color.py" \
  -- "$tmp/c.vdb" "$tmp/render.png" >"$tmp/blender.log" 2>&1
rc=$?
grep -E '^(ok|FAIL|measure)' "$tmp/blender.log"
if [ $rc -ne 0 ]; then echo "FAIL: blender colour check (rc=$rc)"; tail -20 "$tmp/blender.log"; fail=1; fi

den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
$py "$here/tests/cli/lib/write_stack.py" "$den" "$tmp/grey" >/dev/null
o=$tmp/out/o.vdb
expect_error "a grey stack" "holds no colour: it has 1 channel(s), R, G and B need 3" -- convert "$tmp/grey" --rgb -o "$o"
expect_error "a .den volume" "holds no colour (--rgb needs a slice stack or mosaic" -- convert "$den" --rgb -o "$o"
expect_error "with --slab" "--rgb: adds the colour of a whole colour scan" -- convert "$tmp/colour" --rgb --slab 0/2 -o "$o"
exit $fail
