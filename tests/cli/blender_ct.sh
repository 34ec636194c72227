#!/usr/bin/env bash
# The Cranium CT, converted from its DICOM series (samples/make_scan_samples.py), in headless
# Blender: the volume box has the scan's size in millimetres where the grid's world box is, and
# Blender's own Volume to Mesh at the bone iso-value (300 HU) lands within a voxel of the grid's
# iso-surface sampled with python3-openvdb (tests/blender/check_scan_import.py). Blender and
# python3-openvdb are installed by scripts/setup.sh; without them this test fails.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v blender >/dev/null || { echo "FAIL: blender missing (scripts/setup.sh installs it)"; exit 1; }
$py "$here/samples/make_scan_samples.py" "$tmp/s" >/dev/null || { echo "FAIL: make_scan_samples.py"; exit 1; }
# Bone only: the band around 300 HU keeps the file small (what a Blender scene needs).
"$exe" convert "$tmp/s/cranium-dicom" -o "$tmp/ct.vdb" >/dev/null || { echo "FAIL: convert"; exit 1; }
"$exe" info "$tmp/ct.vdb" --json >"$tmp/info.json" || { echo "FAIL: info"; exit 1; }
# The scan's size from pydicom: columns x rows x slices times the spacing.
$py - "$tmp/s/cranium-dicom" "$tmp/expect.json" <<'PY' || { echo "FAIL: pydicom"; exit 1; }
import json, os, sys, pydicom
files = [os.path.join(sys.argv[1], f) for f in os.listdir(sys.argv[1]) if not f.endswith(".txt")]
ds = [pydicom.dcmread(f, stop_before_pixels=True) for f in files]
z = sorted(float(d.ImagePositionPatient[2]) for d in ds)
step = (z[-1] - z[0]) / (len(z) - 1)
d = ds[0]
size = [d.Columns * float(d.PixelSpacing[1]), d.Rows * float(d.PixelSpacing[0]), len(z) * step]
json.dump({"size_mm": size, "iso": 300.0}, open(sys.argv[2], "w"))
PY
blender -b --factory-startup --python-exit-code 1 --python "$here/tests/blender/check_scan_import.py" \
  -- "$tmp/ct.vdb" "$tmp/info.json" "$tmp/expect.json" >"$tmp/blender.log" 2>&1
rc=$?
grep -E '^(ok|FAIL|measure)' "$tmp/blender.log"
if [ $rc -ne 0 ]; then echo "FAIL: blender check (rc=$rc)"; tail -20 "$tmp/blender.log"; exit 1; fi
exit 0
