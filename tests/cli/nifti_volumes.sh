#!/usr/bin/env bash
# NIfTI end to end: the grids scanvdb convert writes hold, at each world point nibabel computes
# from the file (sform, else qform; RAS read as LPS), the value nibabel reads; big-endian,
# 4D and NIfTI-2 files from nibabel's test data, the Cranium CT as NIfTI (the same world as its
# DICOM series) and stored mirrored (a negative determinant: the same picture, pixel for
# pixel). Bad headers get one stderr line naming the file, a non-zero exit and no output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
check_vdb="$py $here/tests/io/check_scan_vdb.py"
nib=/usr/lib/python3/dist-packages/nibabel/tests/data
. "$here/tests/cli/lib/checks.sh"
$py "$here/samples/make_scan_samples.py" "$tmp/s" || { echo "FAIL: make_scan_samples.py"; exit 1; }
s=$tmp/s

check "anatomical.nii (big-endian) converts" "$exe" convert "$nib/anatomical.nii" -o "$tmp/an.vdb"
check "anatomical.nii world points match nibabel" $check_vdb "$tmp/an.vdb" "$nib/anatomical.nii"
check "example4d --volume 1 converts" "$exe" convert "$nib/example4d.nii.gz" --volume 1 -o "$tmp/v1.vdb"
check "example4d volume 1 matches nibabel" $check_vdb "$tmp/v1.vdb" "$nib/example4d.nii.gz" --volume 1
check "volume 1 is not volume 0" bash -c "! $check_vdb '$tmp/v1.vdb' '$nib/example4d.nii.gz' --volume 0"
check "NIfTI-2 converts" "$exe" convert "$nib/example_nifti2.nii.gz" --volume 0 -o "$tmp/n2.vdb"
check "NIfTI-2 matches nibabel" $check_vdb "$tmp/n2.vdb" "$nib/example_nifti2.nii.gz" --volume 0
check "Cranium NIfTI converts" "$exe" convert "$s/cranium.nii.gz" -o "$tmp/ct.vdb"
check "Cranium NIfTI matches nibabel" $check_vdb "$tmp/ct.vdb" "$s/cranium.nii.gz"
check "Cranium NIfTI lands where its DICOM series does" $check_vdb "$tmp/ct.vdb" "$s/cranium-dicom" --points 5
check "mirrored storage converts" bash -c "'$exe' convert '$s/cranium-mirrored.nii.gz' -o '$tmp/mir.vdb' | grep -q 'mirrored storage'"
check "mirrored storage matches nibabel" $check_vdb "$tmp/mir.vdb" "$s/cranium-mirrored.nii.gz"
check "mirrored storage lands where the DICOM series does" $check_vdb "$tmp/mir.vdb" "$s/cranium-dicom" --points 5
check "bone renders of plain and mirrored storage are identical" bash -c "
  '$exe' render '$tmp/ct.vdb' --iso 300 --size 128x128 -o '$tmp/a.png' &&
  '$exe' render '$tmp/mir.vdb' --iso 300 --size 128x128 -o '$tmp/b.png' && cmp -s '$tmp/a.png' '$tmp/b.png'"
check "side views of plain and mirrored storage are identical" bash -c "
  '$exe' render '$tmp/ct.vdb' --iso 300 --azimuth 90 --size 128x128 -o '$tmp/c.png' &&
  '$exe' render '$tmp/mir.vdb' --iso 300 --azimuth 90 --size 128x128 -o '$tmp/d.png' && cmp -s '$tmp/c.png' '$tmp/d.png' &&
  ! cmp -s '$tmp/a.png' '$tmp/c.png'"

# Bad input.
o=$tmp/out/o.vdb
expect_error "4D without --volume" "is 4D with 2 volumes" -- convert "$nib/example4d.nii.gz" -o "$o"
expect_error "volume out of range" "volume 5 does not exist" -- convert "$nib/example4d.nii.gz" --volume 5 -o "$o"
expect_error "--volume on a 3D-only format" "--volume" -- convert "$s/cranium-dicom" --volume 1 -o "$o"
expect_error "--spacing refused" "--spacing: the nifti input carries its own geometry" -- convert "$nib/anatomical.nii" --spacing 1,1,1 -o "$o"
$py - "$s/cranium.nii.gz" "$tmp/plain.nii" "$nib/anatomical.nii" "$tmp/absurd.nii" <<'PY'
import sys, struct, nibabel as nib
nib.save(nib.load(sys.argv[1]), sys.argv[2])
hdr = bytearray(open(sys.argv[3], "rb").read())
struct.pack_into(">4h", hdr, 40, 3, 32767, 32767, 32767)  # big-endian dim[0..3]
open(sys.argv[4], "wb").write(hdr)
PY
head -c 5000000 "$tmp/plain.nii" >"$tmp/short.nii"
expect_error "header claims more data than the file holds" "$tmp/short.nii: header claims 14156128 bytes" -- convert "$tmp/short.nii" -o "$o"
expect_error "absurd dimensions" "$tmp/absurd.nii: header claims" -- convert "$tmp/absurd.nii" -o "$o"
head -c 300000 "$s/cranium.nii.gz" >"$tmp/short.nii.gz"
expect_error "truncated gzip" "$tmp/short.nii.gz" -- convert "$tmp/short.nii.gz" -o "$o"
head -c 100 "$nib/anatomical.nii" >"$tmp/header.nii"
expect_error "truncated header" "$tmp/header.nii" -- convert "$tmp/header.nii" -o "$o"

exit $fail
