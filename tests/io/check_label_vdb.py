#!/usr/bin/python3
"""Independent check of `scanvdb convert --labels`: nibabel reads the segmentation, pyopenvdb
the .vdb. One grid per non-zero label, named as EXPECT says; each grid holds 1 at exactly as
many voxels as the file holds that label; at random voxels of each label (placed in LPS world
by nibabel's affine) that label's grid holds 1 and every other label's grid 0.

Usage: check_label_vdb.py VDB SEGMENTATION.nii[.gz] NAMES.json   (NAMES: {"2": "grey matter"})
"""
import json
import sys

import nibabel as nib
import numpy as np
import pyopenvdb as vdb

vdb_path, seg_path, names_path = sys.argv[1:4]
names = {int(k): v for k, v in json.load(open(names_path)).items()}
img = nib.load(seg_path)
data = np.asarray(img.dataobj)
lps = np.diag([-1.0, -1.0, 1.0, 1.0]) @ img.affine
labels = [int(v) for v in np.unique(data) if v != 0]
grids = {g.name: g for g in vdb.readAll(vdb_path)[0]}
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL " + msg)


expected = {names.get(l, "label_%d" % l): l for l in labels}
if sorted(grids) != sorted(expected):
    fail("grids %s, expected %s" % (sorted(grids), sorted(expected)))
rng = np.random.default_rng(3)
for name, label in expected.items():
    g = grids.get(name)
    if g is None:
        continue
    ones = sum(1 for it in g.citerOnValues() if it.value == 1.0 for _ in range(it.count))
    want = int((data == label).sum())
    print("%s: label %d, %d voxels of value 1, nibabel %d" % (name, label, ones, want))
    if ones != want:
        fail("%s holds %d voxels of 1, the file %d voxels of label %d" % (name, ones, want, label))
    where = np.argwhere(data == label)
    for ijk in where[rng.choice(len(where), size=min(30, len(where)), replace=False)]:
        world = (lps @ np.array([*ijk, 1.0]))[:3]
        for other_name, other in expected.items():
            og = grids.get(other_name)
            if og is None:
                continue
            idx = np.round(og.transform.worldToIndex(tuple(world))).astype(int)
            v = og.getConstAccessor().getValue(tuple(int(c) for c in idx))
            if v != (1.0 if other == label else 0.0):
                fail("voxel %s (label %d) reads %g in grid %s" % (tuple(ijk), label, v, other_name))
                break
print("%s: %d label grids, %d failures" % (vdb_path, len(grids), len(failures)))
sys.exit(1 if failures else 0)
