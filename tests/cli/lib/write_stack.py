"""Writes the slices of a VolPack .den volume (8-bit) as a stack of grey PNG files.

Usage: write_stack.py IN.den OUT_DIR [PREFIX]: OUT_DIR/PREFIX000.png ... (PREFIX: s_). Each
file holds slice k with its rows flipped, so that the stack converts to the .den's grid
(image row 0 is the top, j = ny - 1). Written with zlib alone, so the test needs no imaging
library.
"""
import os
import struct
import sys
import zlib

den, out = sys.argv[1], sys.argv[2]
prefix = sys.argv[3] if len(sys.argv) > 3 else "s_"
data = open(den, "rb").read()
header = struct.unpack("<29h", data[:58])  # little-endian, version 1
nx, ny, nz = header[25], header[26], header[27]  # map_len: the stored volume's size
voxels = data[62:62 + nx * ny * nz]
os.makedirs(out, exist_ok=True)


def chunk(kind, body):
    c = kind + body
    return struct.pack(">I", len(body)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)


for k in range(nz):
    s = voxels[k * nx * ny:(k + 1) * nx * ny]
    rows = [s[j * nx:(j + 1) * nx] for j in range(ny)][::-1]
    raw = b"".join(b"\0" + r for r in rows)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", nx, ny, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(os.path.join(out, f"{prefix}{k:03d}.png"), "wb") as f:
        f.write(png)
