"""Reads a qdgrasp run's grasps.h5 with the ACRONYM loaders' own statements and checks it against
grasps.csv: same count, same success labels, transforms that are rigid and match the CSV pose."""
import csv
import sys

import h5py
import numpy as np

run = sys.argv[1]
f = h5py.File(run + "/grasps.h5", "r")
# The statements of the ACRONYM tools (formats.md).
T = np.array(f["grasps/transforms"])
ok = np.array(f["grasps/qualities/flex/object_in_gripper"])
mesh_file = f["object/file"][()].decode("utf-8")
scale = f["object/scale"][()]

rows = list(csv.DictReader(open(run + "/grasps.csv")))
assert T.shape == (len(rows), 4, 4), (T.shape, len(rows))
assert ok.shape == (len(rows),)
assert [int(r["success"]) for r in rows] == ok.tolist()
assert np.array_equal(ok, np.array(f["grasps/qualities/bullet/object_in_gripper"]))
assert scale == 1.0 and not mesh_file.startswith("/"), (mesh_file, scale)
import os
assert os.path.isfile(os.path.join(run, mesh_file)), mesh_file
R = T[:, :3, :3]
assert np.allclose(np.einsum("nij,nkj->nik", R, R), np.eye(3), atol=1e-9)
assert np.allclose(T[:, 3, :], [0, 0, 0, 1])
for t, r in zip(T, rows):
    assert np.allclose(t[:3, 3], [float(r["x"]), float(r["y"]), float(r["z"])], atol=1e-7)
names = [n.decode("utf-8") for n in f["grasps/joint_names"]]
C = np.array(f["grasps/configurations"])
assert C.shape == (len(rows), len(names))
for j, name in enumerate(names):
    assert np.allclose(C[:, j], [float(r["q_" + name]) for r in rows], atol=1e-7)
for key in ("format", "generator", "units", "gripper_frame", "config", "seed"):
    assert key in f.attrs, key
if len(sys.argv) > 2:
    # Same seed, another run: identical content, dataset by dataset.
    g = h5py.File(sys.argv[2] + "/grasps.h5", "r")
    names = []
    f.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    for name in names:
        a, b = f[name][()], g[name][()]
        assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=np.asarray(a).dtype.kind == "f"), name
    print("grasps.h5 of the second run: identical content (%d datasets)" % len(names))
print("grasps.h5: %d grasps, %d positive, mesh %s: ACRONYM statements OK" % (len(rows), ok.sum(), mesh_file))
