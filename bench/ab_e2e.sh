#!/usr/bin/env bash
# Before and after, end to end: `scanvdb render HEAD.vdb -o OUT.png --iso 0.3 --size SIZE
# --stats` as a user runs it, with two binaries in turns (A, B, A, B, ...), and the median of
# each part over the runs: the process's wall time, run_s (read to last file written), and the
# set-up, trace and write parts of --stats (docs/RENDER.md). docs/BENCHMARKS.md quotes it.
# Usage: bench/ab_e2e.sh BIN_A BIN_B HEAD.vdb [RUNS (default 9)] [SIZE (default 512x512)]
set -euo pipefail
a=$1 b=$2 vdb=$3 runs=${4:-9} size=${5:-512x512}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((i = 0; i < runs; ++i)); do
  for tag in A B; do
    bin=$a
    [ "$tag" = B ] && bin=$b
    start=$(date +%s.%N)
    "$bin" render "$vdb" -o "$work/$tag.png" --iso 0.3 --size "$size" --stats --force \
      2>"$work/$tag.json" >/dev/null
    end=$(date +%s.%N)
    echo "$start $end $(tail -n 1 "$work/$tag.json")" >>"$work/$tag.runs"
  done
done
/usr/bin/python3 - "$work" "$size" <<'PY'
import json, statistics, sys
work, size = sys.argv[1], sys.argv[2]
parts = ["wall", "run_s", "setup_s", "trace_s", "write_s"]
print(f"| {size} | " + " | ".join(parts) + " |\n|---|" + "---:|" * len(parts))
for tag in "AB":
    rows = []
    for line in open(f"{work}/{tag}.runs"):
        start, end, stats = line.split(" ", 2)
        j = json.loads(stats)
        rows.append([float(end) - float(start)] + [j[p] for p in parts[1:]])
    print(f"| {tag} | " + " | ".join("%.4f" % statistics.median(c) for c in zip(*rows)) + " |")
PY
