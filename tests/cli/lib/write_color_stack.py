"""Writes a colour test stack: a ball whose left half (x < nx/2) is red and right half blue.

Usage: write_color_stack.py OUT_DIR: OUT_DIR/c_000.png ... (8-bit RGB PNG, 40x32, 24 slices).
Inside the ball the RGB is (200, 40, 30) on the left and (30, 60, 200) on the right; outside
it is black. Written with zlib alone.
"""
import os
import struct
import sys
import zlib

NX, NY, NZ = 40, 32, 24
LEFT, RIGHT = (200, 40, 30), (30, 60, 200)
def chunk(kind, body):
    c = kind + body
    return struct.pack(">I", len(body)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)


def rgb(i, j, k):
    """The colour at voxel (i, j, k), j counted from the bottom row."""
    if (i - 19.5) ** 2 + (j - 15.5) ** 2 + (k - 11.5) ** 2 > 10.5 ** 2:
        return (0, 0, 0)
    return LEFT if i < NX // 2 else RIGHT


def main(out):
    os.makedirs(out, exist_ok=True)
    for k in range(NZ):
        rows = []
        for row in range(NY):
            j = NY - 1 - row  # image row 0 is the top
            rows.append(b"\0" + bytes(c for i in range(NX) for c in rgb(i, j, k)))
        png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", NX, NY, 8, 2, 0, 0, 0))
        png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
        with open(os.path.join(out, f"c_{k:03d}.png"), "wb") as f:
            f.write(png)


if __name__ == "__main__":
    main(sys.argv[1])
