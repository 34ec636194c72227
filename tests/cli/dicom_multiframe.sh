#!/usr/bin/env bash
# Multi-frame (enhanced) DICOM: an analytic CT volume written by pydicom as one Enhanced CT
# file (frames stored shuffled, per-frame positions and rescale intercepts, shared orientation
# and pixel spacing; tests/io/enhanced_dicom.py) and as a classic one-file-per-slice series.
# Both convert to grids whose every voxel lies at the world point and holds the value the
# analytic definition gives; hostile copies are refused with one line naming the file.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
gen="$py $here/tests/io/enhanced_dicom.py"
. "$here/tests/cli/lib/checks.sh"
$gen make "$tmp/mf" || { echo "FAIL: enhanced_dicom.py make"; exit 1; }
m=$tmp/mf

check "enhanced file converts, frames said" bash -c "'$exe' convert '$m/enhanced.dcm' -o '$tmp/enhanced.vdb' | grep -q '7 frames in 1 file'"
check "enhanced: every voxel at its analytic world point with its HU" $gen check "$tmp/enhanced.vdb"
check "RLE enhanced file converts" "$exe" convert "$m/enhanced-rle.dcm" -o "$tmp/rle.vdb"
check "RLE enhanced: every voxel as the analytic volume" $gen check "$tmp/rle.vdb"
check "classic series of the same volume converts" "$exe" convert "$m/classic" -o "$tmp/classic.vdb"
check "classic series: every voxel as the analytic volume" $gen check "$tmp/classic.vdb"
check "enhanced and classic: the same index-to-world map" $py -c "
import sys, pyopenvdb as vdb
a, b = (vdb.read(f, 'density').transform for f in sys.argv[1:3])
pts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (11, 9, 6)]
d = max(abs(p - q) for x in pts for p, q in zip(a.indexToWorld(x), b.indexToWorld(x)))
print('largest difference', d); sys.exit(d > 1e-6)" "$tmp/enhanced.vdb" "$tmp/classic.vdb"
check "info lists the frames as slices" bash -c "'$exe' info '$m/enhanced.dcm' | grep -q '12x10, 7 slices, spacing 0.6 x 0.8 x 1.5 mm'"
check "the frame folder holds the frames too" bash -c "mkdir '$tmp/folder' && cp '$m/enhanced.dcm' '$tmp/folder/' && '$exe' convert '$tmp/folder' -o '$tmp/folder.vdb' && $gen check '$tmp/folder.vdb'"
check "the rotated grid renders a world-plane slice with a window" "$exe" render "$tmp/enhanced.vdb" --mode slice --axis z --window -100,200 -o "$tmp/slice.png"
# The checker must see a wrong grid: RAS instead of LPS.
check "RAS grid converts" "$exe" convert "$m/enhanced.dcm" --world ras -o "$tmp/ras.vdb"
check "checker refuses the RAS grid" bash -c "! $gen check '$tmp/ras.vdb'"

o=$tmp/out/o.vdb
expect_error "pixel data short of its frames" "$m/short-pixels.dcm: pixel data holds 1440 bytes; its 7 frames need 1680" -- convert "$m/short-pixels.dcm" -o "$o"
expect_error "RLE fragments short of its frames" "$m/short-rle.dcm: compressed pixel data holds 6 fragments, fewer than its 7 frames" -- convert "$m/short-rle.dcm" -o "$o"
expect_error "frame items short of its frames" "$m/frame-items.dcm: has 7 frames but 6 per-frame functional group items" -- convert "$m/frame-items.dcm" -o "$o"
expect_error "a frame without its position" "$m/no-position.dcm (frame 3): has no image position" -- convert "$m/no-position.dcm" -o "$o"
expect_error "a frame off its place" "$m/uneven.dcm (frame 7): uneven slice spacing" -- convert "$m/uneven.dcm" -o "$o"

exit $fail
