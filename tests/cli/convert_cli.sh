#!/usr/bin/env bash
# `scanvdb convert` and `scanvdb info` end to end: the real MRI head converts the same from
# its .den file and from its mosaic, and every kind of bad input gets one clear stderr line
# naming the file, a non-zero exit and no output file.
set -uo pipefail
exe=$1
samples=$2
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then echo "ok: $name"; else echo "FAIL: $name"; fail=1; fi
}

# expect_error NAME NEEDLE OUTPUT -- ARGS...: non-zero exit, one stderr line holding NEEDLE,
# and OUTPUT not created.
expect_error() {
  local name=$1 needle=$2 out=$3; shift 4
  "$exe" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/stderr")
  if [ $rc -ne 0 ] && [ "$lines" -eq 1 ] && grep -qF -- "$needle" "$tmp/stderr" && [ ! -e "$out" ] &&
     [ -z "$(ls -A "$tmp/outdir")" ]; then
    echo "ok: $name"
  else
    echo "FAIL: $name (rc=$rc, $lines stderr lines, output exists: $([ -e "$out" ] && echo yes || echo no))"
    cat "$tmp/stderr"
    ls -A "$tmp/outdir"
    fail=1
  fi
}
mkdir -p "$tmp/outdir"
out=$tmp/outdir/o.vdb

check "version" bash -c "'$exe' --version | grep -q '^scanvdb [0-9]'"
check "convert help has an example" bash -c "'$exe' convert --help | grep -q 'scanvdb convert skull.png'"

"$samples" phantom "$tmp/phantom.png" >/dev/null || { echo "FAIL: make phantom"; exit 1; }
head -c 200000 "$tmp/phantom.png" >"$tmp/truncated.png"
printf 'this is not an image' >"$tmp/text.png"
mkdir -p "$tmp/mixed"
cp "$tmp/phantom.png" "$tmp/mixed/s1.png"

expect_error "missing file" "$tmp/none.png: no such file" "$out" -- convert "$tmp/none.png" --tile 8x8 -o "$out"
expect_error "not an image" "$tmp/text.png" "$out" -- convert "$tmp/text.png" --tile 8x8 -o "$out"
expect_error "truncated image" "$tmp/truncated.png" "$out" -- convert "$tmp/truncated.png" --tile 256x256 -o "$out"
expect_error "tile does not divide" "does not divide" "$out" -- convert "$tmp/phantom.png" --tile 300x256 -o "$out"
expect_error "more slices than tiles" "only 100 tiles" "$out" -- convert "$tmp/phantom.png" --tile 256x256 --slices 101 -o "$out"
expect_error "zero spacing" "spacing" "$out" -- convert "$tmp/phantom.png" --tile 256x256 --spacing 1,0,1 -o "$out"
expect_error "negative spacing" "spacing" "$out" -- convert "$tmp/phantom.png" --tile 256x256 --spacing 1,1,-2 -o "$out"
expect_error "garbage spacing" "spacing" "$out" -- convert "$tmp/phantom.png" --tile 256x256 --spacing 1,1,2x -o "$out"
expect_error "one image without layout" "(--tile WxH or --tiles COLSxROWS)" "$out" -- convert "$tmp/phantom.png" -o "$out"
expect_error "missing output dir" "does not exist" "$tmp/nodir/o.vdb" -- convert "$tmp/phantom.png" --tile 256x256 -o "$tmp/nodir/o.vdb"
expect_error "unwritable output" "/proc/scanvdb-test.vdb" "/proc/scanvdb-test.vdb" -- convert "$tmp/phantom.png" --tile 256x256 -o /proc/scanvdb-test.vdb

printf '\x00\x00\x00\x3f%.0s' $(seq 1 63) >"$tmp/nan.raw"
printf '\x00\x00\xc0\x7f' >>"$tmp/nan.raw"
expect_error "NaN sample" "holds NaN" "$out" -- convert "$tmp/nan.raw" --raw 4,4,4 --type f32 -o "$out"
expect_error "raw size mismatch" "256 bytes" "$out" -- convert "$tmp/nan.raw" --raw 4,4,5 --type f32 -o "$out"

if [ -f "$den" ]; then
  "$samples" mri-mosaic "$den" "$tmp/mri.png" >/dev/null
  cp "$tmp/mri.png" "$tmp/mixed/s2.png"
  expect_error "stack slices of different sizes" "is 1280x1152, but slice 0" "$out" -- convert "$tmp/mixed" -o "$out"
  before=$(md5sum "$den" "$tmp/mri.png")
  check "convert den" "$exe" convert "$den" -o "$tmp/den.vdb"
  check "convert mosaic" "$exe" convert "$tmp/mri.png" --tile 128x128 --slices 84 -o "$tmp/mosaic.vdb"
  check "inputs untouched" test "$before" = "$(md5sum "$den" "$tmp/mri.png")"
  "$exe" info "$tmp/den.vdb" --json >"$tmp/den.json"
  "$exe" info "$tmp/mosaic.vdb" --json >"$tmp/mosaic.json"
  grep -E '"active_voxels"|"world_bbox"|"value_range"' -A0 "$tmp/den.json" >"$tmp/a"
  grep -E '"active_voxels"|"world_bbox"|"value_range"' -A0 "$tmp/mosaic.json" >"$tmp/b"
  check "den and mosaic agree" cmp -s "$tmp/a" "$tmp/b"
  check "info names the grid" grep -q '"name": "density"' "$tmp/den.json"
  check "info has fog class" grep -q '"class": "fog volume"' "$tmp/den.json"
  # The MRI's air noise stays out: tight active region, smaller than the dense array.
  check "sparse beats dense" bash -c "'$exe' convert '$den' -o '$tmp/s.vdb' | grep -Eq 'memory .* = [0-9]{1,2}\.[0-9]% of dense'"
  cp "$tmp/den.vdb" "$tmp/keep.vdb"
  expect_error "existing output without --force" "already exists" "$tmp/outdir/none" -- convert "$den" -o "$tmp/den.vdb"
  check "existing output kept" cmp -s "$tmp/den.vdb" "$tmp/keep.vdb"
  check "--force overwrites" "$exe" convert "$den" -o "$tmp/den.vdb" --force --half
  check "half is smaller" test "$(stat -c %s "$tmp/den.vdb")" -lt "$(stat -c %s "$tmp/keep.vdb")"
  expect_error "info on a non-VDB" "not a VDB file" "$tmp/outdir/none" -- info "$tmp/mri.png"
else
  echo "skip: $den missing (scripts/setup.sh installs libvolpack1-dev)"
fi
exit $fail
