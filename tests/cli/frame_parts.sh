#!/usr/bin/env bash
# Animations rendered in parts: `render --frames N --only A-B` writes frames A..B (numbered
# from 0, like a whole run's files) equal byte for byte to the same frames of the whole run,
# as PNG and EXR; `scanvdb gif` assembles the parts; bad ranges and frames are refused with
# one line, a non-zero exit and no output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
"$exe" convert "$den" -o "$tmp/h.vdb" >/dev/null || { echo "FAIL: convert"; exit 1; }

# Same file bytes; an EXR's capture date (the time of writing) is blanked first.
same_frame() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import re, sys
def body(path):
    data = open(path, "rb").read()
    return re.sub(rb"(capDate\0string\0....)[0-9: ]{19}", rb"\1", data, flags=re.S)
sys.exit(0 if body(sys.argv[1]) == body(sys.argv[2]) else 1)
PY
}
anim=(--size 40x40 --frames 7 --sweep azimuth 0,300)
for ext in png exr; do
  mkdir -p "$tmp/whole_$ext" "$tmp/parts_$ext"
  "$exe" render "$tmp/h.vdb" "${anim[@]}" -o "$tmp/whole_$ext/f_###.$ext"
  "$exe" render "$tmp/h.vdb" "${anim[@]}" -o "$tmp/parts_$ext/f_###.$ext" --only 4-6
  "$exe" render "$tmp/h.vdb" "${anim[@]}" -o "$tmp/parts_$ext/f_###.$ext" --only 0-3
  check "$ext: the parts hold the 7 frames, named as the whole run's" \
    diff <(ls "$tmp/whole_$ext") <(ls "$tmp/parts_$ext")
  check "$ext: the whole run wrote 7 frames" bash -c "[ \$(ls '$tmp/whole_$ext' | wc -l) -eq 7 ]"
  for f in "$tmp/whole_$ext"/*; do
    check "$ext: $(basename "$f") equals the whole run's" same_frame "$f" "$tmp/parts_$ext/$(basename "$f")"
  done
done
check "neighbouring frames differ (a swapped frame would show)" \
  bash -c "! cmp -s '$tmp/whole_png/f_002.png' '$tmp/whole_png/f_003.png'"
differs() { ! same_frame "$1" "$2"; }
check "the comparison sees another frame" differs "$tmp/whole_exr/f_002.exr" "$tmp/whole_exr/f_003.exr"
check "a one-frame part" bash -c "'$exe' render '$tmp/h.vdb' ${anim[*]} -o '$tmp/one_#.png' --only 5 &&
  [ \"\$(ls '$tmp' | grep '^one_')\" = one_5.png ] && cmp '$tmp/one_5.png' '$tmp/whole_png/f_005.png'"
check "gif from the parts" bash -c "'$exe' gif '$tmp'/parts_png/f_*.png -o '$tmp/parts.gif' | grep -q '^7 frames'"
check "the gif is a GIF" bash -c "[ \"\$(head -c 6 '$tmp/parts.gif')\" = GIF89a ]"
check "gif from EXR parts" "$exe" gif "$tmp"/parts_exr/f_000.exr "$tmp"/parts_exr/f_001.exr -o "$tmp/exr.gif"

o=$tmp/out
expect_error "range past the end" "--only: frames 5-7 are not a range of the animation's frames 0-6" -- \
  render "$tmp/h.vdb" "${anim[@]}" -o "$o/f_###.png" --only 5-7
expect_error "reversed range" "--only: frames 3-2" -- render "$tmp/h.vdb" "${anim[@]}" -o "$o/f_###.png" --only 3-2
expect_error "not a range" "--only: 'a-b' is not a frame range" -- render "$tmp/h.vdb" "${anim[@]}" -o "$o/f_###.png" --only a-b
expect_error "a part to a gif" "a part of an animation is written as numbered frames" -- \
  render "$tmp/h.vdb" "${anim[@]}" -o "$o/a.gif" --only 0-3
expect_error "--only without an animation" "--only: renders a part of an animation" -- \
  render "$tmp/h.vdb" -o "$o/f_#.png" --only 0-1
expect_error "gif: a missing frame" "$tmp/parts_png/none.png: no such file" -- \
  gif "$tmp/parts_png/f_000.png" "$tmp/parts_png/none.png" -o "$o/a.gif"
head -c 300 "$tmp/parts_png/f_001.png" >"$tmp/cut.png"
expect_error "gif: a truncated frame" "$tmp/cut.png: cannot read" -- \
  gif "$tmp/parts_png/f_000.png" "$tmp/cut.png" -o "$o/a.gif"
"$exe" render "$tmp/h.vdb" --size 30x20 -o "$tmp/small.png"
expect_error "gif: frames of two sizes" "$tmp/small.png: is 30x20, but the first frame" -- \
  gif "$tmp/parts_png/f_000.png" "$tmp/small.png" -o "$o/a.gif"
expect_error "gif: not a .gif" "the assembled animation must be a .gif file" -- \
  gif "$tmp/parts_png/f_000.png" -o "$o/a.png"
expect_error "gif: existing output" "already exists" -- gif "$tmp/parts_png/f_000.png" -o "$tmp/parts.gif"
exit $fail
