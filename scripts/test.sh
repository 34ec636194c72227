#!/usr/bin/env bash
# The README's second command: set up, build and run every test, run every test again in the
# sanitizer build (scripts/sanitize.sh), then fuzz every reader for a short fixed time
# (docs/FUZZING.md). Each step prints its time.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { # step NAME COMMAND...: runs COMMAND, then prints how long it took
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "test.sh: $name took $((SECONDS - start)) s"
}
step setup bash scripts/setup.sh
step build bash scripts/build.sh
step samples bash samples/make_samples.sh build
step ctest ctest --test-dir build --output-on-failure -j"${JOBS:-2}"
step sanitizers bash scripts/sanitize.sh
step fuzzing bash scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
