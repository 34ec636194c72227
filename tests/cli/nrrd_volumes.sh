#!/usr/bin/env bash
# NRRD end to end: the Cranium CT written as NRRD by samples/make_scan_samples.py (header text
# and samples written there, independently of Teem) in two forms (gzip with an attached header
# in RAS space; raw big-endian with a detached header in LPS space) lands at every world point
# where pydicom puts the same CT's DICOM series, with the same values. Bad input gets one
# stderr line naming the file, a non-zero exit and no output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
check_vdb="$py $here/tests/io/check_scan_vdb.py"
. "$here/tests/cli/lib/checks.sh"
$py "$here/samples/make_scan_samples.py" "$tmp/s" || { echo "FAIL: make_scan_samples.py"; exit 1; }
s=$tmp/s

check "gzip RAS NRRD converts" "$exe" convert "$s/cranium.nrrd" -o "$tmp/a.vdb"
check "gzip RAS NRRD lands where the DICOM series does" $check_vdb "$tmp/a.vdb" "$s/cranium-dicom" --points 5
check "detached big-endian LPS NRRD converts" "$exe" convert "$s/cranium-be.nhdr" -o "$tmp/b.vdb"
check "detached big-endian NRRD lands where the DICOM series does" $check_vdb "$tmp/b.vdb" "$s/cranium-dicom" --points 5

o=$tmp/out/o.vdb
cp "$s/cranium-be.nhdr" "$tmp/short.nhdr"
head -c 1000000 "$s/cranium-be.raw" >"$tmp/cranium-be.raw"
expect_error "header claims more data than the file holds" "$tmp/short.nhdr: header claims 14155776 bytes" -- convert "$tmp/short.nhdr" -o "$o"
head -c 200000 "$s/cranium.nrrd" >"$tmp/short.nrrd"
expect_error "truncated gzip data" "$tmp/short.nrrd: truncated or damaged" -- convert "$tmp/short.nrrd" -o "$o"
printf 'NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4\n\n' >"$tmp/bad.nrrd"
expect_error "bad header" "$tmp/bad.nrrd: is not a readable NRRD" -- convert "$tmp/bad.nrrd" -o "$o"
expect_error "--origin refused" "--origin: the nrrd input carries its own geometry" -- convert "$s/cranium.nrrd" --origin 0,0,0 -o "$o"

exit $fail
