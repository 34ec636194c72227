#!/usr/bin/env bash
# scanvdb view through its HTTP API (no browser), on 127.0.0.1: frames against the exact
# silhouette of a Gaussian blob, the command line reproducing a frame, token and Host checks,
# 400s for bad fields, latest-wins drops, a bounded burst, exit 0 on SIGTERM.
set -euo pipefail
SCANVDB="$1"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
/usr/bin/python3 "$(dirname "$0")/../view/view_http.py" "$SCANVDB" "$T"
