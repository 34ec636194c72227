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
build/scanvdb render out/head.vdb -o out/head.png --iso 0.3 --size 512x512 --force --stats
echo "demo: wrote out/head.vdb and out/head.png"
