#!/usr/bin/python3
"""An analytic CT volume as an Enhanced CT multi-frame file and as a classic series, and the
check of the grids scanvdb converts from them.

The volume: 12 columns (i) x 10 rows (j) x 7 slices (k), Hounsfield units
    hu(i, j, k) = 7 i - 3 j + 11 k + (i j k mod 5) - 200,
stored as unsigned samples with a rescale slope of 1 and an intercept that differs per slice
(-1024 + 5 k), so that the per-frame Pixel Value Transformation must be applied frame by frame.
Geometry: direction cosines turned by 30 degrees about z and 20 about x, 0.6 mm between
columns, 0.8 mm between rows, 1.5 mm between slices, slice 0 at ORIGIN. The multi-frame file
stores its frames in a shuffled order; each frame's position is in its Per-frame Functional
Groups item, the orientation and pixel measures in the Shared Functional Groups.

Usage:
  enhanced_dicom.py make DIR      writes DIR/enhanced.dcm, DIR/classic/ (one file per slice,
                                  shuffled names) and hostile copies of the multi-frame file:
                                  DIR/short-pixels.dcm (pixel data for one frame less),
                                  DIR/frame-items.dcm (one per-frame item too few),
                                  DIR/no-position.dcm (frame 3 without a plane position),
                                  DIR/uneven.dcm (one frame 0.5 mm off its place),
                                  DIR/enhanced-rle.dcm (RLE, one fragment per frame) and
                                  DIR/short-rle.dcm (its last fragment dropped)
  enhanced_dicom.py check VDB...  every voxel of each grid: the world point the analytic
                                  geometry gives it maps back to its index, and holds hu
Prints one line per failure (at most five) and exits non-zero on any.
"""
import math
import os
import random
import sys

import numpy as np

NX, NY, NZ = 12, 10, 7
COL_SPACING, ROW_SPACING, SLICE_SPACING = 0.6, 0.8, 1.5
ORIGIN = np.array([-20.0, 35.5, 110.0])


def rotation():
    a, b = math.radians(30), math.radians(20)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    return rx @ rz


def axes():
    r = rotation()
    row, col = r @ np.array([1.0, 0, 0]), r @ np.array([0, 1.0, 0])
    return row, col, np.cross(row, col)


def hu(i, j, k):
    return 7 * i - 3 * j + 11 * k + (i * j * k) % 5 - 200


def intercept(k):
    return -1024 + 5 * k


def world(i, j, k):
    row, col, normal = axes()
    return ORIGIN + i * COL_SPACING * row + j * ROW_SPACING * col + k * SLICE_SPACING * normal


def stored_slice(k):
    j, i = np.mgrid[0:NY, 0:NX]
    return (hu(i, j, k) - intercept(k)).astype(np.uint16)


def base_dataset(sop_class):
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid

    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.is_little_endian, ds.is_implicit_VR = True, False
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.Modality = "CT"
    ds.PatientName = "Analytic^Volume"
    ds.PatientID = "0"
    ds.StudyInstanceUID = "1.2.826.0.1.3680043.8.498.1"
    ds.Rows, ds.Columns = NY, NX
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
    return ds


def ds_numbers(values):
    return ["%.10g" % v for v in values]


def item(**elements):
    from pydicom.dataset import Dataset

    d = Dataset()
    for key, value in elements.items():
        setattr(d, key, value)
    return d


def enhanced(order):
    """The multi-frame dataset with its frames stored in @a order (slice indices)."""
    from pydicom.sequence import Sequence

    row, col, _ = axes()
    ds = base_dataset("1.2.840.10008.5.1.4.1.1.2.1")  # Enhanced CT Image Storage
    ds.SeriesInstanceUID = "1.2.826.0.1.3680043.8.498.2"
    ds.SeriesDescription = "analytic enhanced"
    ds.NumberOfFrames = len(order)
    ds.SharedFunctionalGroupsSequence = Sequence([item(
        PlaneOrientationSequence=Sequence([item(ImageOrientationPatient=ds_numbers([*row, *col]))]),
        PixelMeasuresSequence=Sequence([item(PixelSpacing=ds_numbers([ROW_SPACING, COL_SPACING]),
                                             SliceThickness="1.5")]))])
    frames = []
    for n, k in enumerate(order):
        frames.append(item(
            FrameContentSequence=Sequence([item(InStackPositionNumber=k + 1)]),
            PlanePositionSequence=Sequence([item(ImagePositionPatient=ds_numbers(world(0, 0, k)))]),
            PixelValueTransformationSequence=Sequence([item(
                RescaleIntercept="%d" % intercept(k), RescaleSlope="1", RescaleType="HU")])))
    ds.PerFrameFunctionalGroupsSequence = Sequence(frames)
    ds.PixelData = np.stack([stored_slice(k) for k in order]).tobytes()
    return ds


def classic(k):
    row, col, _ = axes()
    ds = base_dataset("1.2.840.10008.5.1.4.1.1.2")  # CT Image Storage
    ds.SeriesInstanceUID = "1.2.826.0.1.3680043.8.498.3"
    ds.ImageOrientationPatient = ds_numbers([*row, *col])
    ds.ImagePositionPatient = ds_numbers(world(0, 0, k))
    ds.PixelSpacing = ds_numbers([ROW_SPACING, COL_SPACING])
    ds.SliceThickness = "1.5"
    ds.RescaleIntercept, ds.RescaleSlope = "%d" % intercept(k), "1"
    ds.PixelData = stored_slice(k).tobytes()
    return ds


def make(out):
    os.makedirs(os.path.join(out, "classic"), exist_ok=True)
    order = list(range(NZ))
    random.Random(3).shuffle(order)
    if order == sorted(order):
        sys.exit("enhanced_dicom.py: the shuffle left the frames in order")
    save = lambda ds, name: ds.save_as(os.path.join(out, name), write_like_original=False)
    save(enhanced(order), "enhanced.dcm")
    names = ["s%03d" % random.Random(k).randrange(1000) for k in range(NZ)]
    for k in range(NZ):
        save(classic(k), os.path.join("classic", "%s-%d" % (names[k], NZ - k)))

    ds = enhanced(order)
    ds.PixelData = ds.PixelData[: (NZ - 1) * NX * NY * 2]
    save(ds, "short-pixels.dcm")
    ds = enhanced(order)
    del ds.PerFrameFunctionalGroupsSequence[-1]
    save(ds, "frame-items.dcm")
    ds = enhanced(order)
    del ds.PerFrameFunctionalGroupsSequence[2].PlanePositionSequence
    save(ds, "no-position.dcm")
    ds = enhanced(order)
    moved = ds.PerFrameFunctionalGroupsSequence[order.index(3)].PlanePositionSequence[0]
    _, _, normal = axes()
    moved.ImagePositionPatient = ds_numbers(world(0, 0, 3) + 0.5 * normal)
    save(ds, "uneven.dcm")

    from pydicom.encaps import encapsulate, generate_pixel_data_frame
    from pydicom.uid import RLELossless

    ds = enhanced(order)
    ds.compress(RLELossless)
    save(ds, "enhanced-rle.dcm")
    frames = list(generate_pixel_data_frame(ds.PixelData, NZ))
    ds.PixelData = encapsulate(frames[:-1])
    save(ds, "short-rle.dcm")


def check(paths):
    import pyopenvdb as vdb

    failures = 0
    for path in paths:
        grid = vdb.read(path, "density")
        acc, xf = grid.getConstAccessor(), grid.transform
        bad = 0
        for k in range(NZ):
            for j in range(NY):
                for i in range(NX):
                    idx = np.array(xf.worldToIndex(tuple(world(i, j, k))))
                    got = acc.getValue((i, j, k))
                    if np.abs(idx - (i, j, k)).max() > 1e-4 or got != hu(i, j, k):
                        bad += 1
                        if bad <= 5:
                            print("FAIL %s voxel (%d,%d,%d): world %s -> index %s holds %g, expected %d"
                                  % (path, i, j, k, np.round(world(i, j, k), 4), np.round(idx, 4), got,
                                     hu(i, j, k)))
        active = grid.activeVoxelCount()
        if active > NX * NY * NZ:
            bad += 1
            print("FAIL %s: %d active voxels, the volume has %d" % (path, active, NX * NY * NZ))
        print("%s: %d voxels, %d failures" % (path, NX * NY * NZ, bad))
        failures += bad
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "make":
        make(sys.argv[2])
    elif len(sys.argv) >= 3 and sys.argv[1] == "check":
        check(sys.argv[2:])
    else:
        sys.exit(__doc__)
