#!/usr/bin/env bash
# Messages name the option and its real rule; options that would be silently ignored are
# refused; sizes beyond the machine's memory are refused before anything is allocated.
set -uo pipefail
exe=$1
den=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
[ -r "$den" ] || { echo "FAIL: $den missing (scripts/setup.sh installs libvolpack1-dev)"; exit 1; }
mkdir "$tmp/out"
out=$tmp/out/o.vdb

# refuse NAME NEEDLE [REJECT] -- ARGS...: an error exit (not a signal), one stderr line
# holding NEEDLE and not matching the regex REJECT, and no output.
refuse() {
  local name=$1 needle=$2 reject='[0-9]{40}|ArithmeticError|bad_alloc'
  shift 2
  if [ "$1" != "--" ]; then reject="$reject|$1"; shift; fi
  shift
  "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [ $rc -ne 0 ] && [ $rc -lt 128 ] && [ "$(wc -l <"$tmp/stderr")" -eq 1 ] && grep -qF -- "$needle" "$tmp/stderr" &&
     ! grep -Eq -- "$reject" "$tmp/stderr" && [ -z "$(ls -A "$tmp/out")" ]; then
    echo "ok: $name"
  else
    echo "FAIL: $name (rc=$rc)"; head -c 400 "$tmp/stderr"; echo; ls -A "$tmp/out"; fail=1
  fi
  rm -rf "$tmp/out"; mkdir "$tmp/out" # each case starts from an empty directory
}
head -c 4096 /dev/zero >"$tmp/r16.u8"
"$exe" convert "$den" -o "$tmp/head.vdb" >/dev/null || { echo "FAIL: convert of the sample"; exit 1; }
mkdir "$tmp/mosaic"
"$py" - "$tmp/mosaic/huge.png" <<'PY'
# A 70-odd-byte PNG whose header claims 100000x100000 gray pixels.
import struct, sys, zlib
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"\0" * 16)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
"$py" - "$tmp/mosaic/big.png" <<'PY'
# A real 30000x30000 gray PNG of zeros: under 1 MB of file, 900 MB of pixels, all there.
import struct, sys, zlib
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
n = 30000
z = zlib.compressobj(9)
row = b"\0" * (n + 1)  # the filter byte and the row
data = b"".join(z.compress(row * 100) for _ in range(n // 100)) + z.flush()
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 0, 0, 0, 0))
png += chunk(b"IDAT", data) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY

# --- 11. Messages name the option and the real rule.
refuse "--gutter -1 states the range" "--gutter" -- \
  "$exe" convert "$tmp/mosaic/huge.png" --tile 100x100 --gutter -1 -o "$out"
refuse "--slices 0 states the range" "must be a whole number from 1" -- \
  "$exe" convert "$tmp/mosaic/huge.png" --tile 100x100 --slices 0 -o "$out"
refuse "--step 20 states the range in plain numbers" "--step: must be a number from 0.01 to 16, got '20'" -- \
  "$exe" render "$tmp/head.vdb" --step 20 -o "$tmp/out/s.png"
refuse "--spacing 1e-30 states OpenVDB's smallest voxel" "--spacing: the voxel volume" -- \
  "$exe" convert "$den" --spacing 1e-30,1e-30,1e-30 -o "$out"
refuse "--spacing 1e-5 (a uniform micro-scale in metres) is refused with the rule" "below OpenVDB's smallest, 3e-15" -- \
  "$exe" convert "$den" --spacing 1e-5,1e-5,1e-5 -o "$out"
refuse "--origin 1e38,0,0 states the limit" "--origin: |1e+38| is too far from 0" -- \
  "$exe" convert "$den" --origin 1e38,0,0 -o "$out"
refuse "--raw 1048576,1,1 states the limit" "from 1 to 1000000" "positive integers" -- \
  "$exe" convert "$tmp/r16.u8" --raw 1048576,1,1 -o "$out"
refuse "--header-bytes beyond the file says so" "--header-bytes" "need 0" -- \
  "$exe" convert "$tmp/r16.u8" --raw 16,16,16 --header-bytes 18446744073709551615 -o "$out"

# --- 12. Options that would be ignored are refused.
# The sample-type table also names u32 and f16, which no raw volume holds: not offered.
refuse "--type u32 is not a raw type" "--type: u32 not in {u8,u16,i16,f32}" -- \
  "$exe" convert "$tmp/r16.u8" --raw 16,16,16 --type u32 -o "$out"
refuse "--volume with a .den file" "--volume" -- "$exe" convert "$den" --volume 0 -o "$out"
refuse "--volume with a raw volume" "--volume" -- "$exe" convert "$tmp/r16.u8" --raw 16,16,16 --volume 0 -o "$out"
refuse "--levelset with --mode slice" "--levelset: only applies to the iso-surface modes" -- \
  "$exe" render "$tmp/head.vdb" --mode slice --levelset -o "$tmp/out/x.png"
refuse "--gradient with --mode xray" "--gradient: only applies to --mode normals or phong" -- \
  "$exe" render "$tmp/head.vdb" --mode xray --gradient cd2 -o "$tmp/out/x.png"
refuse "--normals8 without --gradient handfd" "--normals8: only applies with --gradient handfd" -- \
  "$exe" render "$tmp/head.vdb" --normals8 -o "$tmp/out/x.png"
refuse "--normals8 with --mode xray" "only applies to --mode normals or phong" -- \
  "$exe" render "$tmp/head.vdb" --gradient handfd --normals8 --mode xray -o "$tmp/out/x.png"
refuse "--header-bytes -1 is refused, not wrapped" "--header-bytes: must be a whole number from 0" -- \
  "$exe" convert "$tmp/r16.u8" --raw 16,16,16 --header-bytes -1 -o "$out"
refuse "--frame 0 states its rule in words" "--frame: must be a number above 0, got '0'" -- \
  "$exe" render "$tmp/head.vdb" --frame 0 -o "$tmp/out/x.png"
# A message quoting a binary file's bytes stays one printable line.
printf '1 ok\n\001\002bad\n2\n' >"$tmp/binary.lut"
refuse "control bytes in a message are written as \\xNN" 'line 2: '"'"'\x01\x02bad'"'"' is not an integer' -- \
  "$exe" convert "$den" --labels "$tmp/binary.lut" -o "$out"
refuse "--type without --raw" "--type: only applies with --raw" -- "$exe" convert "$den" --type u16 -o "$out"
refuse "--header-bytes without --raw" "--header-bytes: only applies with --raw" -- \
  "$exe" convert "$den" --header-bytes 62 -o "$out"
refuse "--endian without --raw" "--endian: only applies with --raw" -- "$exe" convert "$den" --endian big -o "$out"
refuse "--channel with a raw volume" "--channel: only applies to colour images" -- \
  "$exe" convert "$tmp/r16.u8" --raw 16,16,16 --channel r -o "$out"
refuse "--channel with a .den file" "--channel: only applies to colour images" -- \
  "$exe" convert "$den" --channel g -o "$out"
refuse "--channel rgb is not offered (the colour pass's own choice)" "--channel: rgb not in {auto,r,g,b,a,luma}" -- \
  "$exe" convert "$den" --channel rgb -o "$out"
refuse "--tile with a .den file" "--tile/--tiles: only apply to a mosaic image" -- \
  "$exe" convert "$den" --tile 16x16 -o "$out"
refuse "--tiles with a .den file" "--tile/--tiles: only apply to a mosaic image" -- \
  "$exe" convert "$den" --tiles 2x2 -o "$out"
refuse "--sweep without --frames" "--sweep: needs --frames" -- \
  "$exe" render "$tmp/head.vdb" --sweep azimuth 0,90 -o "$tmp/out/a.gif"
refuse "--fov with the default orthographic camera" "--fov: only applies to --camera persp" -- \
  "$exe" render "$tmp/head.vdb" --fov 30 -o "$tmp/out/a.png"
refuse "--frame with a perspective camera" "--frame: only applies to --camera ortho" -- \
  "$exe" render "$tmp/head.vdb" --camera persp --frame 100 -o "$tmp/out/a.png"
# ... and each is taken with its own projection.
if "$exe" render "$tmp/head.vdb" --camera persp --fov 30 --size 32x32 -o "$tmp/p.png" 2>/dev/null &&
   "$exe" render "$tmp/head.vdb" --camera ortho --frame 100 --size 32x32 -o "$tmp/o.png" 2>/dev/null; then
  echo "ok: --fov with persp and --frame with ortho"
else
  echo "FAIL: --fov with persp or --frame with ortho"; fail=1
fi
# An explicit slice list is read in name order, and the run says so when that is not the order given.
mkdir "$tmp/st"
for i in 2 10; do "$exe" render "$tmp/head.vdb" --mode slice --index $((i * 4)) -o "$tmp/st/s$i.png" 2>/dev/null; done
"$exe" convert "$tmp/st/s10.png" "$tmp/st/s2.png" -o "$tmp/st/a.vdb" >/dev/null 2>"$tmp/stderr"
if grep -q "name order" "$tmp/stderr"; then echo "ok: a reordered slice list is announced"; else echo "FAIL: a reordered slice list is not announced"; fail=1; fi
"$exe" convert "$tmp/st/s2.png" "$tmp/st/s10.png" -o "$tmp/st/b.vdb" >/dev/null 2>"$tmp/stderr"
if [ ! -s "$tmp/stderr" ]; then echo "ok: a list in name order converts silently"; else echo "FAIL: a sorted list warns"; fail=1; fi
refuse "a slice named twice" "is named twice as a slice" -- \
  "$exe" convert "$tmp/st/s2.png" "$tmp/st/s10.png" "$tmp/st/./s2.png" -o "$out"

# --- 13. zip: refused with the reason where OpenVDB would write the grids raw (it drops zip
# for fog volumes and level sets), else it must compress this two-level label volume.
"$py" -c "
import sys
sys.stdout.buffer.write(bytes(200 if (x - 24) ** 2 + (y - 24) ** 2 + (z - 24) ** 2 < 300 else 40 for z in range(48) for y in range(48) for x in range(48)))
" >"$tmp/smooth.u8"
smooth=(convert "$tmp/smooth.u8" --raw 48,48,48 --threshold none)
if "$exe" "${smooth[@]}" --compression zip -o "$tmp/z.vdb" >/dev/null 2>"$tmp/stderr"; then
  "$exe" "${smooth[@]}" --compression none -o "$tmp/n.vdb" >/dev/null
  zs=$(stat -c %s "$tmp/z.vdb"); ns=$(stat -c %s "$tmp/n.vdb")
  if [ "$zs" -lt $((ns / 2)) ]; then echo "ok: --compression zip compresses ($zs < $ns bytes)"; else echo "FAIL: --compression zip wrote $zs bytes, none $ns"; fail=1; fi
else
  refuse "--compression zip is refused with the reason" "--compression: zip is not available" -- \
    "$exe" "${smooth[@]}" --compression zip -o "$out"
fi

# --- 7. Sizes beyond the machine's memory are refused before allocating (here a 4 GiB
# address-space limit stands for a small machine), never a bare exception name.
# AddressSanitizer reserves terabytes of shadow memory at start, so a sanitized executable
# cannot start under any address-space or data limit: there these three run in the Release
# suite only (scripts/test.sh runs both), and this says so.
limit() { bash -c "ulimit -v 4194304; exec \"\$@\"" limit "$@"; }
# A sanitized executable holds AddressSanitizer's entry point, whether the runtime is linked
# in (clang) or a shared library (gcc); grep reads the file itself, so no pipeline can fail.
if grep -q __asan_init "$exe"; then
  echo "note: section 7 (sizes under a 4 GiB limit) runs in the Release suite, not under AddressSanitizer"
else
  refuse "--size 16000x16000 under a 4 GiB limit" "--size: an image of 16000x16000 needs" -- \
    limit "$exe" render "$tmp/head.vdb" --size 16000x16000 -o "$tmp/out/big.png"
  # The PNG's header claims more pixels than its bytes can inflate to: refused from the header.
  refuse "a PNG claiming 100000x100000 with --tile 100000x10000" "huge.png: is a PNG of 100000x100000 pixels" -- \
    limit "$exe" convert "$tmp/mosaic/huge.png" --tile 100000x10000 -o "$out"
  cp "$tmp/mosaic/huge.png" "$tmp/mosaic/huge2.png"
  refuse "the same PNG as a stack slice" "huge.png: is a PNG of 100000x100000 pixels" -- \
    limit "$exe" convert "$tmp/mosaic/huge.png" "$tmp/mosaic/huge2.png" -o "$out"
  # A PNG whose pixels are all there is refused by the memory its reading needs.
  refuse "a real 30000x30000 PNG with --tile 30000x10000 under a 4 GiB limit" "big.png: a row of 30000x10000 pixels of tiles needs" -- \
    limit "$exe" convert "$tmp/mosaic/big.png" --tile 30000x10000 -o "$out"
  # Past the checks, running out of memory is still one line and no output: mimalloc's own
  # operator new would abort() with no message and leave the temporary (tools/Allocator.cpp).
  # The film fits under 3.5 GB; its 8-bit copy for the PNG, after the trace, does not.
  refuse "out of memory after the size check is one line, not an abort" "out of memory" -- \
    bash -c "ulimit -v 3500000; exec \"\$@\"" limit "$exe" render "$tmp/head.vdb" --mode slice \
    --size 11000x11000 -o "$tmp/out/big.png"
fi

exit $fail
