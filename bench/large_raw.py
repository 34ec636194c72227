#!/usr/bin/env python3
"""Writes an N^3 8-bit raw volume for `scanvdb_bench large`: a thick spherical shell
(radii 0.45 to 0.95 of the half-edge) of uniform noise in [60, 250), zero elsewhere, so that
its leaves are dense and Blosc cannot shrink them (a large .vdb for its size in voxels).

Usage: large_raw.py OUT.u8 [N]   (default N = 800; then
       scanvdb convert OUT.u8 --raw N,N,N -o large.vdb)"""
import sys

import numpy as np

out_path = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 800
rng = np.random.default_rng(3)
out = np.memmap(out_path, dtype=np.uint8, mode="w+", shape=(n, n, n))  # z slowest, x fastest
y, x = np.mgrid[0:n, 0:n]
for z in range(n):
    r = np.sqrt((x - n / 2) ** 2 + (y - n / 2) ** 2 + (z - n / 2) ** 2) / (n / 2)
    shell = (r > 0.45) & (r < 0.95)
    out[z] = np.where(shell, 60 + rng.integers(0, 190, size=(n, n)), 0).astype(np.uint8)
out.flush()
