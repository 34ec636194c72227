#!/usr/bin/env bash
# A conversion split into slabs: `convert --slab K/N` for every K, then `merge`, gives the
# file one `convert` writes (the same bytes but the files' random ids; and, read back with
# pyopenvdb, the same grid voxel for voxel), for the MRI head as a .den and as a slice
# stack, for N = 1, 2, 3 and 5 (84 slices: 11 layers of 8, divisible by none), with a band,
# a halo and --half. A slab list with a hole, a duplicate, another split or another
# conversion is refused with one line and no output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
. "$here/tests/cli/lib/checks.sh"
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
/usr/bin/python3 -c 'import pyopenvdb' || { echo "FAIL: pyopenvdb missing (scripts/setup.sh installs python3-openvdb)"; exit 1; }
/usr/bin/python3 "$here/tests/cli/lib/write_stack.py" "$den" "$tmp/stack" || { echo "FAIL: write_stack.py"; exit 1; }
same_grid="/usr/bin/python3 $here/tests/cli/lib/same_grid.py"
# The same file but for the random ids in its first 200 bytes (the file's and the grid's).
same_bytes() { [ "$(stat -c %s "$1")" = "$(stat -c %s "$2")" ] && cmp -s <(tail -c +200 "$1") <(tail -c +200 "$2"); }

split() { # split INPUT N DIR OPTIONS...: every slab of N into DIR/p_K.vdb
  local input=$1 n=$2 dir=$3; shift 3
  mkdir -p "$dir"
  for ((k = 0; k < n; k++)); do "$exe" convert "$input" "$@" --slab "$k/$n" -o "$dir/p_$k.vdb" >/dev/null || return 1; done
}
cases=("$den|1 2 3 5|" "$den|2 5|--iso-range 0.2,0.5 --halo 1" "$den|3|--threshold 0.3 --half"
       "$tmp/stack|2 3|--iso-range 0.2,0.5")
for c in "${cases[@]}"; do
  IFS='|' read -r input ns opts <<<"$c"
  {
    name="$(basename "$input") [${opts:-defaults}]"
    "$exe" convert "$input" $opts -o "$tmp/whole.vdb" --force >/dev/null || { echo "FAIL: convert $name"; fail=1; continue; }
    for n in $ns; do
      rm -rf "$tmp/parts"
      check "$name N=$n: slabs convert" split "$input" "$n" "$tmp/parts" $opts
      check "$name N=$n: merge" "$exe" merge "$tmp"/parts/p_*.vdb -o "$tmp/merged.vdb" --force
      check "$name N=$n: the whole run's bytes" same_bytes "$tmp/whole.vdb" "$tmp/merged.vdb"
      check "$name N=$n: the whole run's grid" $same_grid "$tmp/whole.vdb" "$tmp/merged.vdb"
    done
  }
done
"$exe" convert "$den" --iso-range 0.2,0.5 -o "$tmp/whole.vdb" --force >/dev/null
check "same_grid sees another grid" bash -c "! $same_grid '$tmp/whole.vdb' '$tmp/parts/p_0.vdb' >/dev/null"
check "a slab says which slices it holds" bash -c "'$exe' convert '$den' --slab 1/3 -o '$tmp/one.vdb' | grep -q 'slab 1 of 3: slices 24-55'"

rm -rf "$tmp/p3" "$tmp/p2" "$tmp/pt"
split "$den" 3 "$tmp/p3"; split "$den" 2 "$tmp/p2"; split "$den" 3 "$tmp/pt" --threshold 0.2
o=$tmp/out/m.vdb
expect_error "a hole" "slab 1 of 3 (slices 24-55) is missing: a hole" -- merge "$tmp/p3/p_0.vdb" "$tmp/p3/p_2.vdb" -o "$o"
expect_error "a duplicate" "p_1.vdb: is slab 1 again" -- merge "$tmp/p3/p_0.vdb" "$tmp/p3/p_1.vdb" "$tmp/p3/p_1.vdb" "$tmp/p3/p_2.vdb" -o "$o"
expect_error "another split (overlapping slices)" "$tmp/p2/p_1.vdb: is slab 1 of 2, but" -- \
  merge "$tmp/p3/p_0.vdb" "$tmp/p3/p_1.vdb" "$tmp/p2/p_1.vdb" -o "$o"
expect_error "another conversion" "$tmp/pt/p_1.vdb: has another 'band_lower'" -- \
  merge "$tmp/p3/p_0.vdb" "$tmp/pt/p_1.vdb" "$tmp/p3/p_2.vdb" -o "$o"
expect_error "a whole grid is no slab" "whole.vdb: is not a slab of a split conversion" -- merge "$tmp/whole.vdb" -o "$o"
expect_error "a missing part" "$tmp/p3/p_9.vdb: no such file" -- merge "$tmp/p3/p_0.vdb" "$tmp/p3/p_9.vdb" -o "$o"
expect_error "slab out of range" "--slab: slab 3 of 3 does not exist" -- convert "$den" --slab 3/3 -o "$o"
expect_error "split finer than the layers" "--slab: a split into 12 slabs is finer than the 11 layers" -- \
  convert "$den" --slab 0/12 -o "$o"
expect_error "not K/N" "--slab: '1:3' is not K/N" -- convert "$den" --slab 1:3 -o "$o"
expect_error "a slab of a level set" "--slab: converts a part of the density grid" -- \
  convert "$den" --slab 0/2 --levelset 0.3 -o "$o"
expect_error "existing output" "already exists" -- merge "$tmp/p3"/p_*.vdb -o "$tmp/whole.vdb"
exit $fail
