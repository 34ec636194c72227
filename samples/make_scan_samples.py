#!/usr/bin/python3
"""Makes scanner-format samples from Debian packages.

Usage: make_scan_samples.py OUTDIR

- OUTDIR/cranium-dicom/: the head CT of invesalius-examples (Cranium.inv3: raw little-endian
  int16 matrix.dat, 108x256x256 stored z,y,x, 0.957x0.957x1.5 mm) written as a DICOM CT series,
  one file per slice, in shuffled file names, stored as unsigned values with a rescale
  intercept of -1024 (so that reading it must apply the rescale to get Hounsfield units), plus
  one file that is not DICOM.
- OUTDIR/cranium.nii.gz: the same volume as NIfTI-1 (RAS affine, sform and qform set).
- OUTDIR/cranium-mirrored.nii.gz: the same anatomy stored with i reversed (a negative
  determinant, "radiological" storage): every voxel lands at the same world point.
- OUTDIR/cranium.nrrd: the same volume as NRRD (gzip, attached header, RAS space) and
  OUTDIR/cranium-be.nhdr + cranium-be.raw (detached header, raw big-endian, LPS space).
- OUTDIR/dicom/: copies of pydicom's test series and single files.
"""
import datetime
import os
import random
import shutil
import sys
import tarfile
import tempfile

import numpy as np
import pydicom
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

INV3 = "/usr/share/doc/invesalius-examples/examples/Cranium.inv3"
PYDICOM = os.path.join(os.path.dirname(pydicom.__file__), "data", "test_files")
SPACING = (0.9570312, 0.9570312, 1.5)  # i (columns), j (rows), k (slices), from main.plist


def cranium_volume():
    """The CT as (k, j, i) int16 Hounsfield units in DICOM's storage order: i towards the
    patient's left, j (rows) towards the back, k (slices) towards the head. InVesalius keeps
    VTK's bottom-up rows (row 0 at the back of the head) and slice 0 at the bottom: the rows are
    flipped here."""
    with tempfile.TemporaryDirectory() as tmp:
        with tarfile.open(INV3) as tar:
            member = next(m for m in tar.getmembers() if m.name.endswith("matrix.dat"))
            data = tar.extractfile(member).read()
    vol = np.frombuffer(data, dtype="<i2")
    if vol.size != 108 * 256 * 256:
        sys.exit("make_scan_samples.py: %s: matrix.dat holds %d samples, expected 108x256x256" % (INV3, vol.size))
    return np.ascontiguousarray(vol.reshape(108, 256, 256)[:, ::-1, :])


def lps_affine(nk):
    """Index (i, j, k) -> LPS mm: axial slices, rows towards +y (posterior), the head centred
    on the origin in x and y, slice 0 at z = 0."""
    sx, sy, sz = SPACING
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2] = sx, sy, sz
    m[0, 3] = -(256 - 1) / 2 * sx
    m[1, 3] = -(256 - 1) / 2 * sy
    return m


def write_dicom_series(vol, outdir):
    os.makedirs(outdir, exist_ok=True)
    nk, nj, ni = vol.shape
    m = lps_affine(nk)
    study, series, frame = generate_uid(), generate_uid(), generate_uid()
    names = ["%08X" % n for n in random.Random(11).sample(range(1 << 31), nk)]
    stored = (vol.astype(np.int32) + 1024).clip(0, 65535).astype(np.uint16)
    for k in range(nk):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = "1.2.840.10008.5.1.4.1.1.2"  # CT Image Storage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = Dataset()
        ds.file_meta = meta
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.SOPClassUID = meta.MediaStorageSOPClassUID
        ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.Modality = "CT"
        ds.PatientName = "Cranium^InVesalius"
        ds.PatientID = "CRANIUM"
        ds.SeriesDescription = "Cranium (invesalius-examples)"
        ds.StudyDate = datetime.date(2012, 9, 14).strftime("%Y%m%d")
        ds.SeriesNumber = 1
        # Instance numbers count up the head: the reverse of the file's slice order, so a
        # reader that sorts by instance number instead of position gets the head upside down.
        ds.InstanceNumber = nk - k
        pos = m @ np.array([0, 0, k, 1.0])
        ds.ImagePositionPatient = ["%.6f" % v for v in pos[:3]]
        ds.ImageOrientationPatient = ["1", "0", "0", "0", "1", "0"]
        ds.PixelSpacing = ["%.7f" % SPACING[1], "%.7f" % SPACING[0]]
        ds.SliceThickness = "%.1f" % SPACING[2]
        ds.Rows, ds.Columns = nj, ni
        ds.SamplesPerPixel = 1
        ds.PhotometricInterpretation = "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
        ds.RescaleIntercept, ds.RescaleSlope, ds.RescaleType = "-1024", "1", "HU"
        ds.WindowCenter, ds.WindowWidth = "300", "1500"
        ds.PixelData = stored[k].tobytes()
        ds.save_as(os.path.join(outdir, names[k]), write_like_original=False)
    with open(os.path.join(outdir, "README.txt"), "w") as f:
        f.write("A head CT from invesalius-examples (Cranium.inv3), one DICOM file per slice.\n")


def write_nifti(vol, path, mirrored=False):
    import nibabel as nib

    ras = np.diag([-1.0, -1.0, 1.0, 1.0]) @ lps_affine(vol.shape[0])
    data = vol.transpose(2, 1, 0)
    if mirrored:
        flip = np.eye(4)
        flip[0, 0], flip[0, 3] = -1.0, data.shape[0] - 1
        ras = ras @ flip
        data = data[::-1]
    img = nib.Nifti1Image(np.ascontiguousarray(data), ras)
    img.set_sform(ras, code=1)
    img.set_qform(ras, code=1)
    nib.save(img, path)


def write_nrrd(vol, path, space, big_endian=False, detached=False):
    """NRRD header text written here, samples as numpy stores them: an implementation
    independent of the reader under test (Teem)."""
    import gzip

    lps = lps_affine(vol.shape[0])
    m = np.diag([-1.0, -1.0, 1.0, 1.0]) @ lps if space == "right-anterior-superior" else lps
    dirs = " ".join("(%s)" % ",".join("%.10g" % v for v in m[:3, c]) for c in range(3))
    origin = "(%s)" % ",".join("%.10g" % v for v in m[:3, 3])
    nk, nj, ni = vol.shape
    data = vol.astype(">i2" if big_endian else "<i2").tobytes()
    head = ["NRRD0004", "type: short", "dimension: 3", "space: " + space,
            "sizes: %d %d %d" % (ni, nj, nk), "space directions: " + dirs,
            "kinds: domain domain domain", "endian: " + ("big" if big_endian else "little"),
            "encoding: " + ("raw" if detached else "gzip"), "space origin: " + origin]
    if detached:
        raw = os.path.splitext(path)[0] + ".raw"
        head.append("data file: " + os.path.basename(raw))
        with open(raw, "wb") as f:
            f.write(data)
        with open(path, "w") as f:
            f.write("\n".join(head) + "\n")
    else:
        with open(path, "wb") as f:
            f.write(("\n".join(head) + "\n\n").encode())
            f.write(gzip.compress(data))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_scan_samples.py OUTDIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for src, dst in [("dicomdirtests/98892001/CT5N", "dicom/CT5N"), ("dicomdirtests/77654033/CT2", "dicom/CT2")]:
        shutil.rmtree(os.path.join(out, dst), ignore_errors=True)
        shutil.copytree(os.path.join(PYDICOM, src), os.path.join(out, dst))
    for name in sorted(os.listdir(PYDICOM)):
        if name == "CT_small.dcm" or name.startswith("MR_small"):
            shutil.copy(os.path.join(PYDICOM, name), os.path.join(out, "dicom", name))
    vol = cranium_volume()
    tmp = os.path.join(out, "cranium-dicom.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    write_dicom_series(vol, tmp)
    shutil.rmtree(os.path.join(out, "cranium-dicom"), ignore_errors=True)
    os.rename(tmp, os.path.join(out, "cranium-dicom"))
    write_nifti(vol, os.path.join(out, "cranium.nii.gz"))
    write_nifti(vol, os.path.join(out, "cranium-mirrored.nii.gz"), mirrored=True)
    write_nrrd(vol, os.path.join(out, "cranium.nrrd"), "right-anterior-superior")
    write_nrrd(vol, os.path.join(out, "cranium-be.nhdr"), "left-posterior-superior", big_endian=True, detached=True)


if __name__ == "__main__":
    main()
