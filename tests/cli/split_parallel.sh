#!/usr/bin/env bash
# The split work runs under GNU parallel as it would on many machines: the frames of an
# animation rendered in parts (`render --only`) by parallel jobs, then assembled (`gif`), and
# a conversion split into slabs (`convert --slab {}/N`) by parallel jobs, then merged
# (`merge`); each result equals the single run's (frame files byte for byte, the merged
# grid voxel for voxel and byte for byte but the files' ids). Fails when `parallel` is
# missing (scripts/setup.sh installs it). docs/SCALE.md shows the same with Slurm.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"
command -v parallel >/dev/null || { echo "FAIL: GNU parallel missing (scripts/setup.sh installs parallel)"; exit 1; }
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
/usr/bin/python3 -c 'import pyopenvdb' || { echo "FAIL: pyopenvdb missing (scripts/setup.sh installs python3-openvdb)"; exit 1; }
/usr/bin/python3 "$here/tests/cli/lib/write_stack.py" "$den" "$tmp/stack" || { echo "FAIL: write_stack.py"; exit 1; }
export exe

# --- Slabs: 3 jobs, 2 at a time, each converting one z-range of the stack.
n=3
"$exe" convert "$tmp/stack" --iso-range 0.2,0.6 -o "$tmp/whole.vdb" >/dev/null
mkdir -p "$tmp/parts"
check "parallel converts the $n slabs" \
  parallel --halt now,fail=1 -j 2 "'$exe' convert '$tmp/stack' --iso-range 0.2,0.6 --slab {}/$n -o '$tmp/parts/p_{}.vdb' >/dev/null" ::: $(seq 0 $((n - 1)))
check "the $n parts exist" bash -c "[ \$(ls '$tmp/parts' | wc -l) -eq $n ]"
check "merge" "$exe" merge "$tmp"/parts/*.vdb -o "$tmp/merged.vdb"
check "the merged grid is the single run's, voxel for voxel" \
  /usr/bin/python3 "$here/tests/cli/lib/same_grid.py" "$tmp/whole.vdb" "$tmp/merged.vdb"
check "the merged file is the single run's but for its ids" bash -c \
  "[ \$(stat -c %s '$tmp/whole.vdb') = \$(stat -c %s '$tmp/merged.vdb') ] && cmp -s <(tail -c +200 '$tmp/whole.vdb') <(tail -c +200 '$tmp/merged.vdb')"

# --- Frames: 10 frames in parts of 4 (0-3, 4-7, 8-9), 3 jobs.
"$exe" convert "$den" -o "$tmp/h.vdb" >/dev/null
anim="--size 40x40 --frames 10 --sweep azimuth 0,324"
mkdir -p "$tmp/whole_f" "$tmp/part_f"
"$exe" render "$tmp/h.vdb" $anim -o "$tmp/whole_f/f_####.png"
"$exe" render "$tmp/h.vdb" $anim -o "$tmp/whole.gif"
check "parallel renders the parts" \
  parallel --halt now,fail=1 -j 2 "'$exe' render '$tmp/h.vdb' $anim --only {} -o '$tmp/part_f/f_####.png'" ::: 0-3 4-7 8-9
check "the parts hold the whole run's 10 frame files" diff <(ls "$tmp/whole_f") <(ls "$tmp/part_f")
for f in "$tmp/whole_f"/*.png; do
  check "$(basename "$f") is the whole run's" cmp "$f" "$tmp/part_f/$(basename "$f")"
done
check "gif of the parts" bash -c "'$exe' gif '$tmp'/part_f/f_*.png -o '$tmp/parts.gif' | grep -q '^10 frames'"
check "it is as long as the single run's GIF" bash -c \
  "[ \$(stat -c %s '$tmp/parts.gif') = \$(stat -c %s '$tmp/whole.gif') ]"
exit $fail
