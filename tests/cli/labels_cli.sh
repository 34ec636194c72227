#!/usr/bin/env bash
# `scanvdb convert --labels`: ITK's k-means segmentation of a T1 MRI (insighttoolkit5-examples,
# labels 1-6) becomes one grid per label, named from a CSV, ITK-SNAP or FreeSurfer lookup table;
# tests/io/check_label_vdb.py checks names, voxel counts and world placement against nibabel.
# Bad input gets one stderr line, a non-zero exit and no output.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
seg=/usr/share/doc/insighttoolkit5-examples/examples/Data/KmeansTest_T1KmeansPrelimSegmentation.nii.gz
. "$here/tests/cli/lib/checks.sh"
[ -f "$seg" ] || { echo "FAIL: $seg missing (scripts/setup.sh installs insighttoolkit5-examples)"; exit 1; }
printf 'value,name\n2,grey matter\n3,white_matter\n' >"$tmp/lut.csv"
printf '# ITK-SnAP Label Description File\n    0     0    0    0        0  0  0    "Clear Label"\n    4   255    0    0        1  1  1    "CSF"\n' >"$tmp/itksnap.txt"
printf '#No. Label Name: R G B A\n5  Left-Cortex  220 20 10 0\n6  Right-Cortex 220 20 100 0\n' >"$tmp/fs.txt"
echo '{"2": "grey matter", "3": "white_matter"}' >"$tmp/csv.json"
echo '{"0": "Clear Label", "4": "CSF"}' >"$tmp/itksnap.json"
echo '{"5": "Left-Cortex", "6": "Right-Cortex"}' >"$tmp/fs.json"
echo '{}' >"$tmp/none.json"

check "labels without a table" "$exe" convert "$seg" --labels -o "$tmp/none.vdb"
check "unnamed label grids match nibabel" $py "$here/tests/io/check_label_vdb.py" "$tmp/none.vdb" "$seg" "$tmp/none.json"
for t in csv:lut.csv itksnap:itksnap.txt fs:fs.txt; do
  kind=${t%%:*} file=${t#*:}
  check "labels named from a $kind table" "$exe" convert "$seg" --labels "$tmp/$file" -o "$tmp/$kind.vdb"
  check "$kind-named label grids match nibabel" $py "$here/tests/io/check_label_vdb.py" "$tmp/$kind.vdb" "$seg" "$tmp/$kind.json"
done
check "the checker sees wrong names" bash -c "! $py '$here/tests/io/check_label_vdb.py' '$tmp/csv.vdb' '$seg' '$tmp/none.json'"

o=$tmp/out/o.vdb
printf '2,grey\n2,again\n' >"$tmp/twice.csv"
expect_error "label named twice" "$tmp/twice.csv: line 2: label 2 is named twice" -- convert "$seg" --labels "$tmp/twice.csv" -o "$o"
expect_error "missing table" "$tmp/none.csv" -- convert "$seg" --labels "$tmp/none.csv" -o "$o"
$py -c "import sys, numpy as np, nibabel as nib; nib.save(nib.Nifti1Image(np.full((4, 4, 4), 0.5, np.float32), np.eye(4)), sys.argv[1])" "$tmp/float.nii"
expect_error "fractional values are no labels" "$tmp/float.nii: slice 0 holds 0.500000: a label volume holds integers" -- convert "$tmp/float.nii" --labels -o "$o"
expect_error "labels exclude --levelset" "--labels" -- convert "$seg" --labels --levelset 0.5 -o "$o"
exit $fail
