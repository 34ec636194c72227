#!/usr/bin/env bash
# The README's second command: set up, build and run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
bash samples/make_samples.sh build
ctest --test-dir build --output-on-failure -j"${JOBS:-2}"
