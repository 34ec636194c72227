#!/usr/bin/env bash
# Installs every Debian package scanvdb needs to build, test, make its samples and run its
# benchmarks. Idempotent: installs only what is missing. Needs root (or sudo) on Debian bookworm.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libopenvdb-dev libboost-iostreams-dev libtbb-dev
  libblosc-dev zlib1g-dev # the .vdb checks read Blosc headers and compute CRC-32
  libopenimageio-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
  libvolpack1-dev       # the real MRI head sample (brainsmall.den)
  libopenvdb-tools      # vdb_render and vdb_tool: the peer in benchmarks and checks
  gnuplot-nox           # the speed-against-error plot of scanvdb_bench accuracy
  python3               # small PNG/JSON checks in the CLI tests
  libnanovdb-dev        # convert --nanovdb (OpenToNanoVDB, IO)
  libnanovdb-tools      # nanovdb_validate: checks what convert --nanovdb writes
  python3-openvdb       # the interchange test reads our files with pyopenvdb
  blender               # the interchange test imports and renders our files headless
  clang-format          # the format check (scripts/check_format.sh)
  clang libclang-rt-14-dev  # libFuzzer targets and the sanitizer build
  libgdcm-dev           # DICOM series (decoding, sorting, geometry)
  libnifti2-dev         # NIfTI-1/2
  libteem-dev teem-apps # NRRD (and unu, which makes the NRRD sample)
  zlib1g-dev            # gzip NRRD/NIfTI data, streamed slice by slice
  python3-pydicom python3-nibabel python3-numpy  # independent geometry checks; DICOM samples
  invesalius-examples   # a real head CT (Cranium.inv3), made into DICOM/NIfTI/NRRD samples
  insighttoolkit5-examples  # NIfTI volumes with a label file
  libcpp-httplib-dev    # the viewer's HTTP server
  libmimalloc-dev       # the executable's allocator, with 2 MiB pages (docs/BUILDING.md)
  libhwy-dev            # Highway: SIMD kernels with run-time dispatch (render/SampleRun.h)
  chromium chromium-driver python3-selenium  # the viewer's browser test
  parallel              # the split-and-merge test
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
