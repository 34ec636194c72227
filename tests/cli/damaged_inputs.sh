#!/usr/bin/env bash
# Damaged and lying inputs end to end: one stderr line naming the file, a non-zero exit, no
# output, and no allocation the file cannot justify. The Cranium CT as gzip NRRD and .nii.gz
# (samples/make_scan_samples.py) with one byte flipped where Python's zlib still decodes the
# stream but reports "incorrect data check", and with the gzip trailer cut off (Python: "ended
# before the end-of-stream marker"); a NIfTI float volume holding one NaN; NIfTI headers whose
# vox_offset or sform no grid can use; a 68-byte PNG claiming 10^6 x 10^6 pixels.
set -uo pipefail
exe=$1
here=$(cd "$(dirname "$0")/../.." && pwd)
py=/usr/bin/python3
. "$here/tests/cli/lib/checks.sh"
$py "$here/samples/make_scan_samples.py" "$tmp/s" >/dev/null || { echo "FAIL: make_scan_samples.py"; exit 1; }
s=$tmp/s
o=$tmp/out/o.vdb

$py - "$s" "$tmp" <<'PY' || { echo "FAIL: damaged copies"; exit 1; }
import struct, sys, zlib
s, t = sys.argv[1:]

def crc_only_flip(name, at, bit):
    """A copy of name with one bit flipped at or after byte at, where the stream still decodes
    and only its check fails (Python's zlib says so): the first such byte from at on."""
    data = open(f"{s}/{name}", "rb").read()
    start = data.find(b"\n\n") + 2 if name.endswith(".nrrd") else 0
    for a in range(at, at + 4000):
        d = bytearray(data)
        d[a] ^= bit
        try:
            zlib.decompress(bytes(d[start:]), 31)
        except zlib.error as e:
            if "incorrect data check" in str(e):
                return bytes(d)
    sys.exit(f"no byte from {at} on damages only the check of {name}")

def write(name, data):
    open(f"{t}/{name}", "wb").write(data)

write("flipped.nrrd", crc_only_flip("cranium.nrrd", 1996591, 4))
write("flipped.nii.gz", crc_only_flip("cranium.nii.gz", 1384096, 0x40))
for name in ("cranium.nrrd", "cranium.nii.gz"):
    cut = open(f"{s}/{name}", "rb").read()[:-8]
    d = zlib.decompressobj(31)
    d.decompress(cut[cut.find(b"\n\n") + 2:] if name.endswith(".nrrd") else cut)
    assert not d.eof, name  # Python: the stream ends before its trailer
    write("cut-" + name, cut)

# NIfTI-1, 10x10x10 FLOAT32, little endian.
h = bytearray(352)
struct.pack_into("<i", h, 0, 348)
struct.pack_into("<8h", h, 40, 3, 10, 10, 10, 1, 1, 1, 1)
struct.pack_into("<hh", h, 70, 16, 32)
struct.pack_into("<8f", h, 76, *[1.0] * 8)
struct.pack_into("<f", h, 108, 352.0)
h[344:348] = b"n+1\0"
values = [0.5 + i for i in range(1000)]
def nifti(header, samples=values):
    return bytes(header) + struct.pack("<1000f", *samples)
nan = list(values)
nan[(5 * 10 + 2) * 10 + 3] = float("nan")  # slice 5, voxel (3, 2)
write("nan.nii", nifti(h, nan))
for name, offset in (("off0", 0.0), ("offnan", float("nan")), ("off1e20", 1e20),
                     ("off348", 348.0), ("offpast", 99999.0)):
    g = bytearray(h)
    struct.pack_into("<f", g, 108, offset)
    write(name + ".nii", nifti(g))
g = bytearray(h)
struct.pack_into("<h", g, 254, 1)  # sform_code 1, srow all zero
write("sformzero.nii", nifti(g))
struct.pack_into("<12f", g, 280, 1, 0, 0, 0, 0, float("nan"), 0, 0, 0, 0, 1, 0)
write("sformnan.nii", nifti(g))

def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
ihdr = struct.pack(">IIBBBBB", 10**6, 10**6, 8, 0, 0, 0, 0)  # 8-bit gray
write("claim.png", b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
      chunk(b"IDAT", zlib.compress(b"\0" * 16, 9)) + chunk(b"IEND", b""))
PY

t=$tmp
check "the undamaged NRRD converts" "$exe" convert "$s/cranium.nrrd" -o "$tmp/a.vdb"
check "the undamaged NIfTI converts" "$exe" convert "$s/cranium.nii.gz" -o "$tmp/b.vdb"
expect_error "gzip NRRD with a wrong CRC" "$t/flipped.nrrd: gzip data is damaged: incorrect data check" -- convert "$t/flipped.nrrd" -o "$o"
expect_error ".nii.gz with a wrong CRC" "$t/flipped.nii.gz: gzip data is damaged: incorrect data check" -- convert "$t/flipped.nii.gz" -o "$o"
expect_error "gzip NRRD without its trailer" "$t/cut-cranium.nrrd: gzip data is damaged: unexpected end of file" -- convert "$t/cut-cranium.nrrd" -o "$o"
expect_error ".nii.gz without its trailer" "$t/cut-cranium.nii.gz: gzip data is damaged: unexpected end of file" -- convert "$t/cut-cranium.nii.gz" -o "$o"
# Slabs: one that ends before the last slice reads no trailer; the one holding it checks all.
check "a slab before the damage's check converts" "$exe" convert "$t/flipped.nrrd" --slab 0/4 -o "$tmp/slab0.vdb"
expect_error "the slab holding the last slice checks the stream" "$t/flipped.nrrd: gzip data is damaged" -- convert "$t/flipped.nrrd" --slab 3/4 -o "$o"

expect_error "NIfTI float NaN" "$t/nan.nii: slice 5 voxel (3, 2) holds NaN" -- convert "$t/nan.nii" -o "$o"
expect_error "vox_offset 0 in a single file" "$t/off0.nii: header's vox_offset 0 is not a byte offset" -- convert "$t/off0.nii" -o "$o"
expect_error "vox_offset NaN" "$t/offnan.nii: header's vox_offset nan is not a byte offset" -- convert "$t/offnan.nii" -o "$o"
expect_error "vox_offset 1e20" "$t/off1e20.nii: header's vox_offset 1.00000002e+20 is not" -- convert "$t/off1e20.nii" -o "$o"
expect_error "vox_offset inside the header" "$t/off348.nii: header's vox_offset 348 is not" -- convert "$t/off348.nii" -o "$o"
expect_error "vox_offset past the file" "$t/offpast.nii: header's vox_offset 99999 lies past the end" -- convert "$t/offpast.nii" -o "$o"
expect_error "NaN sform names the file" "$t/sformnan.nii: index-to-world map (sform) is not finite" -- convert "$t/sformnan.nii" -o "$o"
expect_error "zero sform names the file" "$t/sformzero.nii: index-to-world map (sform) is singular" -- convert "$t/sformzero.nii" -o "$o"

# The PNG is refused from its header, before its pixels are allocated (it took 5 GB).
expect_error "PNG claiming more than its bytes hold" "$t/claim.png: is a PNG of 1000000x1000000 pixels" -- convert "$t/claim.png" --tile 1000x1000 -o "$o"
check "the PNG's refusal stays under 1 GB" /usr/bin/python3 - "$exe" "$t/claim.png" "$tmp/png.vdb" <<'PY'
import resource, subprocess, sys
exe, png, out = sys.argv[1:4]
subprocess.run([exe, "convert", png, "--tile", "1000x1000", "-o", out],
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
sys.exit(0 if resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss < 1000000 else 1)
PY

exit $fail
