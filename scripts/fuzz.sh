#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, AddressSanitizer + UndefinedBehaviorSanitizer)
# in build-fuzz/ and runs each one for SECONDS (default 20: the CI run). Seeds: the committed
# inputs under tests/fuzz/TARGET/ and the corpus fuzz_make_seeds writes from the samples; what
# a run learns stays in build-fuzz/corpus/TARGET/ for the next run. A crash, timeout, leak or
# out-of-memory leaves its input in build-fuzz/artifacts/TARGET/ and fails the script: once it
# is fixed, copy the input to tests/fuzz/TARGET/ so that the normal suite replays it.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (longer runs: docs/FUZZING.md; FUZZ_CHUNK: the
# seconds one fuzzer process runs at most, default 120)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-${FUZZ_SECONDS:-20}}
shift || true
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Debug -DSCANVDB_BUILD_FUZZERS=ON \
  -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build build-fuzz -j"${JOBS:-2}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$PWD/scripts/sanitizers/ubsan.supp"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizers/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1"
[ -f samples/data/brainsmall.den ] || bash samples/make_samples.sh build
rm -rf build-fuzz/seeds
build-fuzz/fuzz/fuzz_make_seeds samples/data build-fuzz/seeds
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(FuzzDen FuzzDicom FuzzImage FuzzMosaic FuzzNifti FuzzNrrd FuzzRaw FuzzStack FuzzVdb)
failed=()
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/artifacts/$t" "tests/fuzz/$t"
  start=$SECONDS
  # At most CHUNK seconds per process: GDCM's bundled libjpeg leaks about 0.7 MB on every
  # damaged JPEG stream (suppressed: third-party), so FuzzDicom's memory grows by about 0.7 GB
  # a minute and one long process would end at -rss_limit_mb. The corpus carries over.
  chunk=${FUZZ_CHUNK:-120}
  status=ok
  runs=0
  : >"build-fuzz/$t.log"
  for ((left = secs; left > 0; left -= chunk)); do
    if ! "build-fuzz/fuzz/$t" "build-fuzz/corpus/$t" "build-fuzz/seeds/$t" "tests/fuzz/$t" \
      -max_total_time="$((left < chunk ? left : chunk))" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t/" >"build-fuzz/$t.part.log" 2>&1; then
      status=FAILED
    fi
    cat "build-fuzz/$t.part.log" >>"build-fuzz/$t.log"
    n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/$t.part.log" | grep -o '[0-9]*$' || echo 0)
    runs=$((runs + ${n:-0}))
    [ "$status" = ok ] || break
  done
  rm -f "build-fuzz/$t.part.log"
  [ "$status" = ok ] || failed+=("$t")
  echo "fuzz: $t: $status, ${runs:-0} runs in $((SECONDS - start)) s," \
    "$(ls "build-fuzz/artifacts/$t" | wc -l) artifact(s)"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (logs build-fuzz/TARGET.log, inputs build-fuzz/artifacts/TARGET/)" >&2
  exit 1
fi
