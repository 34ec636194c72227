#!/usr/bin/env bash
# Compiler time of a cold build, per object, summed by kind (shipped code, test code, links):
# the measurement behind the tables of docs/BUILDING.md ("Compile time", "Sanitizer build").
# Usage: bench/compile_times.sh BUILD_DIR [cmake configure arguments...]
#   BUILD_DIR must not exist, so that nothing is reused; this script is the compiler and linker
#   launcher (no compiler cache), the build runs with two jobs (JOBS=N to change), and the times
#   are wall seconds of each compile and link, kept in BUILD_DIR/compile-times.log.
set -euo pipefail
if [ "${1:-}" = --log ]; then # launcher mode: --log LOG COMMAND...
  log=$2
  shift 2
  out="" prev=""
  for a in "$@"; do
    [ "$prev" = -o ] && out=$a
    prev=$a
  done
  start=$(date +%s.%N)
  rc=0
  "$@" || rc=$?
  awk -v a="$start" -v b="$(date +%s.%N)" -v o="$out" 'BEGIN { printf "%.3f\t%s\n", b - a, o }' >>"$log"
  exit $rc
fi
dir=${1:?usage: bench/compile_times.sh BUILD_DIR [cmake arguments...]}
shift
[ -e "$dir" ] && { echo "compile_times: $dir exists; a cold build needs a new folder" >&2; exit 1; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd) # the caller's path, before the move to the repository root
log=$dir/compile-times.log
cd "$(dirname "$0")/.."
launcher="$PWD/bench/compile_times.sh;--log;$log"
cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" -DCMAKE_CXX_LINKER_LAUNCHER="$launcher" "$@" >/dev/null
start=$SECONDS
cmake --build "$dir" -j"${JOBS:-2}" >/dev/null
echo "build wall: $((SECONDS - start)) s"
awk -F'\t' '
  $2 !~ /\.o$/ { links += $1; nl++; next }
  $2 ~ /Test\.dir|scanvdb_test_support\.dir|replay_/ { test += $1; nt++; next }
  { code += $1; nc++ }
  END { printf "shipped code: %d objects, %.0f s\ntest code: %d objects, %.0f s\nlinks: %d, %.0f s\n", nc, code, nt, test, nl, links }
' "$log"
