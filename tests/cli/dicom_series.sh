#!/usr/bin/env bash
# DICOM series end to end: scanvdb convert's grids are checked against pydicom's geometry and
# values (tests/io/check_scan_vdb.py, read back with pyopenvdb) for pydicom's test series
# (CT5N: file names in reverse z order; CT2: a gap), every MR_small transfer syntax against
# the uncompressed file, and the Cranium CT written as a shuffled DICOM series (HU through a
# rescale intercept). Bad input gets one stderr line naming the file, a non-zero exit and no
# output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
check_vdb="$py $here/tests/io/check_scan_vdb.py"
. "$here/tests/cli/lib/checks.sh"
$py "$here/samples/make_scan_samples.py" "$tmp/s" || { echo "FAIL: make_scan_samples.py"; exit 1; }
d=$tmp/s/dicom

# Geometry and values against pydicom.
check "CT5N converts" "$exe" convert "$d/CT5N" -o "$tmp/ct5n.vdb"
check "CT5N sorted by position, world points match pydicom" $check_vdb "$tmp/ct5n.vdb" "$d/CT5N"
check "CT2 gap filled with --allow-gaps" bash -c "'$exe' convert '$d/CT2' --allow-gaps -o '$tmp/ct2.vdb' | grep -q 'filled 161 missing slice'"
check "CT2 world points match pydicom" $check_vdb "$tmp/ct2.vdb" "$d/CT2"
check "CT_small converts" "$exe" convert "$d/CT_small.dcm" -o "$tmp/ctsmall.vdb"
check "CT_small HU match pydicom's rescale" $check_vdb "$tmp/ctsmall.vdb" "$d/CT_small.dcm"
for f in "$d"/MR_small*.dcm; do
  n=$(basename "$f" .dcm)
  check "$n converts" "$exe" convert "$f" -o "$tmp/$n.vdb"
  check "$n equals the uncompressed values" $check_vdb "$tmp/$n.vdb" "$f" --truth "$d/MR_small.dcm"
done
# The checker itself must see a wrong file: RLE values against another image.
check "checker refuses wrong values" bash -c "! $check_vdb '$tmp/ctsmall.vdb' '$d/CT_small.dcm' --truth '$d/MR_small.dcm'"

c=$tmp/s/cranium-dicom
check "Cranium series converts, README ignored" bash -c "'$exe' convert '$c' -o '$tmp/ct.vdb' | grep -q 'ignored 1 file'"
check "Cranium HU and world points match pydicom" $check_vdb "$tmp/ct.vdb" "$c" --points 10
check "Cranium --world ras converts" "$exe" convert "$c" --world ras -o "$tmp/ct-ras.vdb"
check "Cranium RAS world points match pydicom" $check_vdb "$tmp/ct-ras.vdb" "$c" --points 10 --world ras
check "RAS grid fails the LPS check" bash -c "! $check_vdb '$tmp/ct-ras.vdb' '$c' --points 2"
check "metadata: frame, unit, rescale" bash -c "'$exe' info '$tmp/ct.vdb' | grep -q 'meta world_frame: LPS' &&
  '$exe' info '$tmp/ct.vdb' | grep -q 'meta value_unit: HU' && '$exe' info '$tmp/ct.vdb' | grep -q 'meta rescale_intercept: -1024'"
check "bone renders" "$exe" render "$tmp/ct.vdb" --iso 300 --size 64x64 -o "$tmp/bone.png"

# Oblique and tilted series: CT5N turned 30 degrees about the patient's z and x, and CT5N
# with each slice shifted along y (a gantry tilt: a sheared stack), written by pydicom.
$py - "$d/CT5N" "$tmp/oblique" "$tmp/tilted" <<'PY'
import math, os, sys, numpy as np, pydicom
src, oblique, tilted = sys.argv[1:4]
a, b = math.radians(30), math.radians(30)
rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
r = rx @ rz
for out in (oblique, tilted):
    os.makedirs(out)
for name in os.listdir(src):
    ds = pydicom.dcmread(os.path.join(src, name))
    iop = np.array([float(v) for v in ds.ImageOrientationPatient])
    ipp = np.array([float(v) for v in ds.ImagePositionPatient])
    ds.ImageOrientationPatient = ["%.9f" % v for v in np.concatenate([r @ iop[:3], r @ iop[3:]])]
    ds.ImagePositionPatient = ["%.6f" % v for v in r @ ipp]
    ds.save_as(os.path.join(oblique, name))
    ds = pydicom.dcmread(os.path.join(src, name))
    ds.ImagePositionPatient = ["%.6f" % v for v in ipp + np.array([0, 0.4 * ipp[2], 0])]
    ds.save_as(os.path.join(tilted, name))
PY
check "oblique series converts to an affine map" bash -c "'$exe' convert '$tmp/oblique' -o '$tmp/oblique.vdb' &&
  '$exe' info '$tmp/oblique.vdb' | grep -q 'transform: \"AffineMap\"'"
check "oblique world points match pydicom" $check_vdb "$tmp/oblique.vdb" "$tmp/oblique"
check "tilted series converts, tilt said" bash -c "'$exe' convert '$tmp/tilted' -o '$tmp/tilted.vdb' | grep -q 'gantry tilt of 21.8'"
check "tilted world points match pydicom" $check_vdb "$tmp/tilted.vdb" "$tmp/tilted"
check "oblique grid renders" "$exe" render "$tmp/oblique.vdb" --iso 0 --size 32x32 -o "$tmp/oblique.png"

# Series listing and choice.
mkdir -p "$tmp/two"
cp -r "$d/CT5N" "$d/CT2" "$tmp/two/"
check "info lists both series" bash -c "'$exe' info '$tmp/two' | grep -q '2 DICOM series' &&
  '$exe' info '$tmp/two' | grep -q '1: .* CT .SmartScore - Gated 0.5 sec. 16x16, 5 slices, spacing 0.488281 x 0.488281 x 2.5 mm'"
check "largest series by default, said in one line" bash -c "'$exe' convert '$tmp/two' -o '$tmp/two1.vdb' | grep -q '2 series; reading 1, the largest'"
check "--series 2 picks CT2" bash -c "'$exe' convert '$tmp/two' --series 2 --allow-gaps -o '$tmp/two2.vdb' && $check_vdb '$tmp/two2.vdb' '$d/CT2'"

# Bad input.
o=$tmp/out/o.vdb
expect_error "gap refused" "17136: a gap of 161 missing slice(s)" -- convert "$d/CT2" -o "$o"
head -c 20000 "$d/CT_small.dcm" >"$tmp/truncated.dcm"
expect_error "truncated DICOM" "$tmp/truncated.dcm: damaged or truncated DICOM" -- convert "$tmp/truncated.dcm" -o "$o"
$py - "$d/CT_small.dcm" "$tmp/nopixels.dcm" "$d/CT5N/2062" "$tmp/mixed.dcm" <<'PY'
import sys, pydicom
ds = pydicom.dcmread(sys.argv[1]); del ds.PixelData; ds.save_as(sys.argv[2])
ds = pydicom.dcmread(sys.argv[1]); ds.SeriesInstanceUID = pydicom.dcmread(sys.argv[3]).SeriesInstanceUID
ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]; ds.save_as(sys.argv[4])
PY
expect_error "missing pixel data" "$tmp/nopixels.dcm: holds no pixel data" -- convert "$tmp/nopixels.dcm" -o "$o"
mkdir -p "$tmp/nodicom"; echo "not a scan" >"$tmp/nodicom/notes.txt"
expect_error "folder without DICOM" "$tmp/nodicom" -- convert "$tmp/nodicom" -o "$o"
mkdir -p "$tmp/dup"; cp "$d/CT5N/"* "$tmp/dup/"; cp "$d/CT5N/2392" "$tmp/dup/copy-of-2392"
expect_error "duplicate position" "repeats the slice position" -- convert "$tmp/dup" -o "$o"
mkdir -p "$tmp/mixed"; cp "$d/CT5N/"* "$tmp/mixed/"; cp "$tmp/mixed.dcm" "$tmp/mixed/"
expect_error "mixed slice size" "$tmp/mixed/mixed.dcm: is 128x128, other slices of the series are 16x16" -- convert "$tmp/mixed" -o "$o"
$py - "$d/CT5N" "$tmp/uneven" "$tmp/turned" <<'PY'
import os, shutil, sys, pydicom
src, uneven, turned = sys.argv[1:4]
for out in (uneven, turned):
    shutil.copytree(src, out)
ds = pydicom.dcmread(os.path.join(uneven, "2693"))  # the middle slice, 0.5 mm off its place
ds.ImagePositionPatient = [ds.ImagePositionPatient[0], ds.ImagePositionPatient[1], float(ds.ImagePositionPatient[2]) + 0.5]
ds.save_as(os.path.join(uneven, "2693"))
ds = pydicom.dcmread(os.path.join(turned, "3023"))  # one slice turned by 90 degrees
ds.ImageOrientationPatient = [0, 1, 0, -1, 0, 0]
ds.save_as(os.path.join(turned, "3023"))
PY
expect_error "uneven spacing" "uneven slice spacing" -- convert "$tmp/uneven" -o "$o"
expect_error "mixed orientation" "$tmp/turned/3023: has another orientation" -- convert "$tmp/turned" -o "$o"
expect_error "--spacing refused" "--spacing: the dicom input carries its own geometry" -- convert "$d/CT5N" --spacing 1,1,1 -o "$o"
expect_error "--origin refused" "--origin: the dicom input carries its own geometry" -- convert "$d/CT5N" --origin 1,1,1 -o "$o"
expect_error "no such series" "no series '7'" -- convert "$tmp/two" --series 7 -o "$o"
expect_error "bad --world value" "--world" -- convert "$d/CT5N" --world rasx -o "$o"

exit $fail
