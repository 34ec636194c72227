#!/usr/bin/env bash
# scanvdb view in headless Chromium (Selenium): the page opens on the MRI head, u and d move
# the iso-value by its step (and back to the same picture), a drag turns the view; the
# status line and the picture follow. Fails when the browser is missing (scripts/setup.sh).
# SCANVDB_VIEW_SCREENSHOT=FILE.png also saves a screenshot of the page.
set -euo pipefail
SCANVDB="$1"
MAKE_SAMPLES="$2"
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
[ -f "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh: libvolpack1-dev)" >&2; exit 1; }
"$MAKE_SAMPLES" mri-mosaic "$den" "$T/mri-mosaic.png"
/usr/bin/python3 "$(dirname "$0")/../view/view_browser.py" "$SCANVDB" "$T/mri-mosaic.png" "$T" \
  ${SCANVDB_VIEW_SCREENSHOT:+"$SCANVDB_VIEW_SCREENSHOT"}
