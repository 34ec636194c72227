#!/usr/bin/env bash
# A slice stack that stops halfway: a file missing from the middle of the numbering, a file
# cut short, an empty file or one that is no image, at slice 40 of 84. Each gets one stderr
# line naming the file, a non-zero exit and no output (whole conversions and slabs alike);
# a slab that does not read the damaged slice converts.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
/usr/bin/python3 "$here/tests/cli/lib/write_stack.py" "$den" "$tmp/good" || { echo "FAIL: write_stack.py"; exit 1; }
o=$tmp/out/o.vdb
check "the whole stack converts" "$exe" convert "$tmp/good" -o "$tmp/good.vdb"
rm -f "$tmp/out"/*

fresh() { rm -rf "$tmp/s"; cp -r "$tmp/good" "$tmp/s"; }
fresh; rm "$tmp/s/s_040.png"
expect_error "a slice missing from the middle" \
  "$tmp/s/s_040.png: missing from the stack: slice 39 is s_039.png, the next file is s_041.png" -- \
  convert "$tmp/s" -o "$o"
expect_error "a missing slice, files named on the command line" "s_040.png: missing from the stack" -- \
  convert "$tmp"/s/s_0*.png -o "$o"
expect_error "a missing slice, one slab" "s_040.png: missing from the stack" -- \
  convert "$tmp/s" --slab 0/3 -o "$o"
fresh; rm "$tmp/s/s_000.png" "$tmp/s/s_083.png"
check "a stack numbered from 1 to 82 converts" "$exe" convert "$tmp/s" -o "$tmp/ends.vdb"
fresh; for k in $(seq 1 2 83); do rm "$tmp/s/s_$(printf %03d "$k").png"; done
check "every other slice (a regular step of 2) converts" "$exe" convert "$tmp/s" -o "$tmp/even.vdb"

fresh; head -c 3000 "$tmp/good/s_040.png" >"$tmp/s/s_040.png"
expect_error "a slice cut short" "$tmp/s/s_040.png: cannot read rows" -- convert "$tmp/s" -o "$o"
expect_error "a slice cut short, the slab that reads it" "$tmp/s/s_040.png: cannot read rows" -- \
  convert "$tmp/s" --slab 1/3 -o "$o"
check "a slice cut short, a slab that does not read it" "$exe" convert "$tmp/s" --slab 2/3 -o "$tmp/p2.vdb"
fresh; : >"$tmp/s/s_040.png"
expect_error "an empty slice" "$tmp/s/s_040.png: cannot read as an image" -- convert "$tmp/s" -o "$o"
fresh; echo "not a picture" >"$tmp/s/s_040.png"
expect_error "a slice that is no image" "$tmp/s/s_040.png: cannot read as an image" -- convert "$tmp/s" -o "$o"
check "no temporary is left beside the outputs" bash -c "[ -z \"\$(ls -A '$tmp/out')\" ]"
exit $fail
