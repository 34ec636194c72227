#!/usr/bin/env bash
# Builds scanvdb with AddressSanitizer, and UndefinedBehaviorSanitizer on the library and the
# CLI (Debug, -O1), in build-asan/ and runs the whole ctest suite with it (the benchmark program
# is not built: no test uses it). scripts/test.sh runs it after the Release suite;
# docs/BUILDING.md has its time. Any sanitizer report fails a test: UBSan errors are fatal
# (-fno-sanitize-recover), ASan stops at its first error, LeakSanitizer runs at every exit.
# The suppression files name only reports inside third-party libraries, each with its reason.
# Usage: scripts/sanitize.sh   (after the samples exist: scripts/test.sh makes them)
set -euo pipefail
cd "$(dirname "$0")/.."
# clang, as for the fuzzers: it compiles this tree about a quarter faster than gcc. Alignment
# reports stay recoverable so that scripts/sanitizers/ubsan.supp can silence the one in TBB's
# concurrent_hash_map; every other report is fatal.
# AddressSanitizer everywhere; UndefinedBehaviorSanitizer on the code that ships (the library,
# the CLI: SCANVDB_CODE_FLAGS), not on the test code, where its checks of OpenVDB's templates
# instantiated for test set-up cost a third of the test code's compile time (docs/BUILDING.md).
# The test code is compiled at -O1 as the rest (the top CMakeLists.txt defaults it to -O0).
asan="-O1 -fsanitize=address -fno-omit-frame-pointer"
ubsan="-fsanitize=undefined -fno-sanitize-recover=all -fsanitize-recover=alignment"
# Debug's own flags are pinned to -g1 (line tables: the reports name file and line) so that
# nothing of a Release configuration (-O3, NDEBUG) reaches this tree, whatever its cache held
# before; full -g costs about a third more compile time on 2 cores for no better report.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DSCANVDB_BUILD_BENCH=OFF -DSCANVDB_ALLOCATOR=system -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$asan" -DCMAKE_CXX_FLAGS_DEBUG="-g1" -DSCANVDB_CODE_FLAGS="$ubsan" \
  -DSCANVDB_TEST_FLAGS="-O1" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j"${JOBS:-2}"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$PWD/scripts/sanitizers/ubsan.supp"
# Left out, each with its reason (docs/BUILDING.md, "Sanitizer build"):
# - cli.view_browser: under ASan a 512x512 Phong frame takes ~4.6 s, longer than the browser
#   test's waits for a picture that follows the view; the Release suite runs it.
excluded='^cli\.view_browser$'
ctest --test-dir build-asan --output-on-failure -j"${JOBS:-2}" -E "$excluded"
