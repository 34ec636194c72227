#!/usr/bin/env bash
# scanvdb view's display window (--window and the request field) through its HTTP API:
# slice and mip grey against the window formula, x-ray, presets, the command line, defaults.
set -euo pipefail
SCANVDB="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
/usr/bin/python3 "$(dirname "$0")/../view/view_window.py" "$SCANVDB" "$T"
