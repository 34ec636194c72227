#!/usr/bin/env bash
# Before and after: the trace time of two scanvdb binaries on the same views, run alternately
# (A, B, A, B, ...) so that a shared machine's drift falls on both, with the least of the runs
# kept for each (docs/BENCHMARKS.md quotes its output). It also checks that both draw the same
# pictures: the EXRs (colour, depth, normals, position) of each view must be identical to the
# byte but for the header's capture date, and the PNGs identical to the byte or, where the
# binaries compress PNGs differently, in their pixels (scanvdb_bench png --same-pixels, from
# the build directory beside this script); otherwise it says which differ.
# The views: the iso-surface (`--iso 0.3`, Phong) from several sides, and x-ray and MIP.
# Usage: bench/ab_trace.sh BIN_A BIN_B HEAD.vdb [RUNS (default 5)] [THREADS (default 1)]
set -euo pipefail
a=$1 b=$2 vdb=$3 runs=${4:-5} threads=${5:-1}
bench=$(dirname "$0")/../build/scanvdb_bench
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
views=(
  "face512|--size 512x512"
  "side512|--size 512x512 --azimuth 90"
  "oblique512|--size 512x512 --azimuth 35 --elevation 25"
  "face512-persp|--size 512x512 --camera persp --fov 40"
  "oblique1024-persp|--size 1024x1024 --azimuth 35 --elevation 25 --camera persp --fov 40"
  "face1024|--size 1024x1024"
  "xray512|--size 512x512 --mode xray"
  "mip512|--size 512x512 --mode mip"
  "xray1024-oblique|--size 1024x1024 --mode xray --azimuth 35 --elevation 25"
  "mip1024-persp|--size 1024x1024 --mode mip --camera persp --fov 40"
)
trace() { # trace BIN VIEW TAG ARGS...: prints the trace seconds of one render to a PNG
  local bin=$1 view=$2 tag=$3
  shift 3
  "$bin" render "$vdb" -o "$work/$view-$tag.png" --iso 0.3 --threads "$threads" --force \
    --stats "$@" 2>&1 >/dev/null | sed -n 's/.*"trace_s":\([0-9.e-]*\).*/\1/p'
}
pictures() { # pictures BIN VIEW TAG ARGS...: the view's PNG and EXR, untimed
  local bin=$1 view=$2 tag=$3
  shift 3
  "$bin" render "$vdb" -o "$work/$view-$tag.png" --aov "$work/$view-$tag.exr" --iso 0.3 \
    --threads "$threads" --force "$@"
}
same_exr() { # same_exr A B: the two files are equal once their capDate values are blanked
  /usr/bin/python3 - "$1" "$2" <<'PY'
import re, sys
def body(path):
    data = open(path, "rb").read()
    # The attribute: name, type, a 4-byte little-endian size, then the value.
    m = re.search(rb"capDate\0string\0(....)", data, re.DOTALL)
    if m:
        n = int.from_bytes(m.group(1), "little")
        data = data[:m.end()] + bytes(n) + data[m.end() + n:]
    return data
sys.exit(0 if body(sys.argv[1]) == body(sys.argv[2]) else 1)
PY
}
printf '| view | A trace s | B trace s | A / B |\n|---|---:|---:|---:|\n'
for entry in "${views[@]}"; do
  view=${entry%%|*}
  read -r -a args <<<"${entry#*|}"
  bestA=inf bestB=inf
  for ((i = 0; i < runs; ++i)); do
    ta=$(trace "$a" "$view" A "${args[@]}")
    tb=$(trace "$b" "$view" B "${args[@]}")
    bestA=$(awk -v x="$ta" -v y="$bestA" 'BEGIN { print (y == "inf" || x < y) ? x : y }')
    bestB=$(awk -v x="$tb" -v y="$bestB" 'BEGIN { print (y == "inf" || x < y) ? x : y }')
  done
  ratio=$(awk -v x="$bestA" -v y="$bestB" 'BEGIN { printf "%.3f", x / y }')
  printf '| %s | %.4f | %.4f | %s |\n' "$view" "$bestA" "$bestB" "$ratio"
  pictures "$a" "$view" A "${args[@]}"
  pictures "$b" "$view" B "${args[@]}"
  cmp -s "$work/$view-A.png" "$work/$view-B.png" ||
    "$bench" png --same-pixels "$work/$view-A.png" "$work/$view-B.png" >/dev/null ||
    echo "ab_trace: $view: the PNGs differ"
  same_exr "$work/$view-A.exr" "$work/$view-B.exr" || echo "ab_trace: $view: the EXRs differ"
done
