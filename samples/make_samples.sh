#!/usr/bin/env bash
# Makes the sample inputs under samples/data from Debian's MRI head and a synthetic phantom.
# Usage: samples/make_samples.sh BUILD_DIR
set -euo pipefail
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
data="$here/data"
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
mkdir -p "$data"
if [ ! -f "$den" ]; then
  echo "make_samples.sh: $den missing: run scripts/setup.sh (package libvolpack1-dev)" >&2
  exit 1
fi
cp -f "$den" "$data/brainsmall.den"
[ -f "$data/mri-mosaic.png" ] || "$build/make_samples" mri-mosaic "$data/brainsmall.den" "$data/mri-mosaic.png"
[ -f "$data/phantom-mosaic.png" ] || "$build/make_samples" phantom "$data/phantom-mosaic.png"
# Scanner formats: pydicom's test series and files, and the Cranium CT of invesalius-examples as
# a DICOM series and NIfTI (samples/make_scan_samples.py).
[ -d "$data/cranium-dicom" ] || /usr/bin/python3 "$here/make_scan_samples.py" "$data"
