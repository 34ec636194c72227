#!/usr/bin/env bash
# The README's first command: set up, build, make the samples, convert the real MRI head and
# render it. Outputs land in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
bash samples/make_samples.sh build
mkdir -p out
build/scanvdb convert samples/data/mri-mosaic.png --tile 128x128 --slices 84 -o out/head.vdb --force
build/scanvdb info out/head.vdb
# The sample holds sagittal slices: its face looks along -x with the top of the head at -y.
face=(--eye -300,72.5,41.5 --lookat 63.5,72.5,41.5 --up 0,-1,0)
build/scanvdb render out/head.vdb -o out/head.png --iso 0.2 --size 512x512 "${face[@]}" --force --stats
build/scanvdb render out/head.vdb -o out/head-sweep.gif --size 256x256 "${face[@]}" \
  --frames 12 --sweep iso 0.15,0.45 --force
# A real head CT as a DICOM series (patient coordinates, Hounsfield units): its bone surface
# from the front, and a coronal slice in the bone window.
build/scanvdb info samples/data/cranium-dicom
build/scanvdb convert samples/data/cranium-dicom -o out/ct.vdb --force
build/scanvdb render out/ct.vdb -o out/ct-bone.png --iso 300 --force
build/scanvdb render out/ct.vdb -o out/ct-slice.png --mode slice --axis y --window bone --force
echo "demo: wrote out/head.vdb, out/head.png, out/head-sweep.gif, out/ct.vdb, out/ct-bone.png and out/ct-slice.png"
