#!/usr/bin/env bash
# The executable allocates through mimalloc with 2 MiB pages asked for, and
# MIMALLOC_LARGE_OS_PAGES=0 turns them off (the sanitizer build keeps glibc's malloc, and none).
set -euo pipefail
SCANVDB="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
/usr/bin/python3 "$(dirname "$0")/../view/huge_pages.py" "$SCANVDB" "$T" "${SCANVDB_ALLOCATOR:?set by ctest}"
