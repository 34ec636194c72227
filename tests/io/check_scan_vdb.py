#!/usr/bin/python3
"""Independent check of a converted DICOM series or NIfTI file: pydicom (or nibabel) computes where each voxel lies in the
patient (ImagePositionPatient + ImageOrientationPatient * PixelSpacing) and its value
(the stored sample through the rescale), pyopenvdb reads the .vdb scanvdb wrote; at each
checked world point the grid must hold that value, on an exact voxel centre.

NIfTI: nibabel's affine (sform, else qform) and scaled data; NIfTI's RAS is LPS with x and y
negated.

Usage: check_scan_vdb.py VDB PATH [--truth DICOM_FILE] [--world lps|ras] [--points N] [--volume T]
  PATH: a DICOM folder or file, or a .nii/.nii.gz file.
  --truth: take the values from this (uncompressed) file instead, for transfer-syntax checks.
Prints one line per failure and exits non-zero on any.
"""
import argparse
import os
import random
import sys

import numpy as np
import pydicom
import pyopenvdb as vdb


def dicom_files(path):
    if os.path.isfile(path):
        return [path]
    out = []
    for root, _, names in os.walk(path):
        for n in names:
            f = os.path.join(root, n)
            with open(f, "rb") as fh:
                head = fh.read(132)
            if len(head) == 132 and head[128:] == b"DICM":
                out.append(f)
    return out


def check_nifti(a, acc, xf, flip):
    import nibabel as nib

    img = nib.load(a.dicom)
    data = img.get_fdata(dtype=np.float64)
    if data.ndim == 4:
        data = data[..., a.volume]
    ras = img.affine
    to_lps = np.diag([-1.0, -1.0, 1.0, 1.0])
    rng = random.Random(7)
    n = data.shape
    picks = [(0, 0, 0), (n[0] - 1, n[1] - 1, n[2] - 1), (n[0] - 1, 0, 0), (0, n[1] - 1, 0), (0, 0, n[2] - 1),
             (n[0] // 2, n[1] // 2, n[2] // 2)]
    picks += [tuple(rng.randrange(d) for d in n) for _ in range(a.points * 20)]
    failures = 0
    for ijk in picks:
        world = (to_lps @ ras @ np.array([*ijk, 1.0]))[:3] * flip
        idx = np.array(xf.worldToIndex(tuple(world)))
        near = np.round(idx)
        got = acc.getValue(tuple(int(v) for v in near))
        want = data[ijk]
        if np.abs(idx - near).max() > 1e-3 or abs(got - want) > 1e-3 * max(1.0, abs(want)):
            failures += 1
            if failures <= 5:
                print("FAIL %s voxel %s: world %s -> index %s holds %g, nibabel %g"
                      % (a.dicom, ijk, np.round(world, 4), np.round(idx, 4), got, want))
    print("%s: %d world points, %d failures" % (a.vdb, len(picks), failures))
    sys.exit(1 if failures else 0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vdb")
    ap.add_argument("dicom")
    ap.add_argument("--truth")
    ap.add_argument("--world", default="lps")
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--volume", type=int, default=0)
    a = ap.parse_args()

    grid = vdb.read(a.vdb, "density")
    acc = grid.getConstAccessor()
    xf = grid.transform
    flip = np.array([-1.0, -1.0, 1.0]) if a.world == "ras" else np.ones(3)
    if a.dicom.endswith(".nii") or a.dicom.endswith(".nii.gz"):
        return check_nifti(a, acc, xf, flip)
    series = {}
    for f in dicom_files(a.dicom):
        ds = pydicom.dcmread(f)
        if "PixelData" in ds:
            series.setdefault(ds.SeriesInstanceUID, []).append((f, ds))
    files = max(series.values(), key=len)
    truth = pydicom.dcmread(a.truth) if a.truth else None
    rng = random.Random(7)
    failures = points = 0
    for f, ds in files:
        src = truth if truth is not None else ds
        hu = pydicom.pixel_data_handlers.util.apply_modality_lut(src.pixel_array, src).astype(np.float64)
        ipp = np.array([float(v) for v in ds.ImagePositionPatient])
        iop = np.array([float(v) for v in ds.ImageOrientationPatient])
        row_spacing, col_spacing = (float(v) for v in ds.PixelSpacing)
        rows, cols = hu.shape
        picks = [(0, 0), (cols - 1, 0), (0, rows - 1), (cols - 1, rows - 1), (cols // 2, rows // 2)]
        picks += [(rng.randrange(cols), rng.randrange(rows)) for _ in range(a.points)]
        for i, j in picks:
            world = (ipp + i * col_spacing * iop[:3] + j * row_spacing * iop[3:]) * flip
            idx = np.array(xf.worldToIndex(tuple(world)))
            near = np.round(idx)
            got = acc.getValue(tuple(int(v) for v in near))
            points += 1
            if np.abs(idx - near).max() > 1e-3 or abs(got - hu[j, i]) > 1e-3 * max(1.0, abs(hu[j, i])):
                failures += 1
                if failures <= 5:
                    print("FAIL %s voxel (%d,%d): world %s -> index %s holds %g, pydicom %g"
                          % (f, i, j, np.round(world, 4), np.round(idx, 4), got, hu[j, i]))
    print("%s: %d files, %d world points, %d failures" % (a.vdb, len(files), points, failures))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
