"""qdgrasp.run against `qdgrasp run` (the same seed gives the same run folder and dataset),
reading runs and datasets into arrays, and coverage against `qdgrasp coverage`."""
import csv
import json

import numpy as np
import pytest

import qdgrasp
from conftest import run_program
from run_compare import compare_runs

SMALL = dict(batch_size=100, budget=250)  # 3 generations of 100


@pytest.fixture(scope="module")
def runs(program, scene, tmp_path_factory):
    """The same search from Python and from the program, each into a run folder."""
    base = tmp_path_factory.mktemp("runs")
    hand, mug = scene
    seen = []
    py_run = qdgrasp.run(hand, mug, "contact_me_scs", seed=3, threads=2, out=base / "python",
                         record_evaluations=True, on_generation=seen.append, **SMALL)
    run_program(program, "run", "--hand", "builtin:parallel", "--object", "builtin:mug", "--method", "contact_me_scs",
                "--seed", 3, "--threads", 1, "--batch", SMALL["batch_size"], "--budget", SMALL["budget"],
                "--evaluations", "--out", base / "program")
    return py_run, base / "python", base / "program", seen


def test_same_run_folder_as_the_program(runs):
    _, py_dir, program_dir, _ = runs
    assert compare_runs(str(py_dir), str(program_dir)) == []
    # The same configuration but the thread count (2 from Python, 1 from the program).
    def config(d):
        return [line for line in (d / "config.yaml").read_text().splitlines() if not line.startswith("threads:")]
    assert config(py_dir) == config(program_dir)
    summary = json.loads((py_dir / "summary.json").read_text())
    assert summary["evaluations"] == 300 and not summary["interrupted"]


def test_returned_dataset_is_the_files(runs):
    out, py_dir, _, seen = runs
    g = out["grasps"]
    with open(py_dir / "grasps.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    n = len(rows)
    assert len(g["id"]) == n and g["transforms"].shape == (n, 4, 4) and g["genome"].shape == (n, 7)
    assert [int(r["id"]) for r in rows] == g["id"].tolist()
    assert [r["success"] == "1" for r in rows] == g["success"].tolist()
    assert [int(r["fitness"]) for r in rows] == g["fitness"].tolist()
    csv_poses = np.array([[float(r[k]) for k in ("x", "y", "z", "qx", "qy", "qz", "qw")] for r in rows])
    assert np.allclose(csv_poses, g["mesh_poses"], atol=1e-8)
    assert np.allclose(g["transforms"][:, :3, 3], g["mesh_poses"][:, :3])
    back = qdgrasp.read_run(py_dir)
    assert np.array_equal(back["success"], g["success"])
    assert np.array_equal(back["fitness"], g["fitness"].astype(float))
    assert np.allclose(back["joints"], g["joints_after"])
    assert back["transforms"].shape == (n, 4, 4) and back["summary"]["successes"] == out["stats"]["successes"]
    assert back["stats"]["evaluations"].tolist() == [100, 200, 300]
    assert [s["generation"] for s in seen] == [0, 1, 2] and seen[-1]["successes"] == out["stats"]["successes"]


def test_read_grasps_shapes_and_dtypes(runs):
    _, py_dir, _, _ = runs
    h5 = qdgrasp.read_grasps(py_dir / "grasps.h5")
    n = h5["grasps/transforms"].shape[0]
    assert h5["grasps/transforms"].dtype == np.float64 and h5["grasps/transforms"].shape[1:] == (4, 4)
    assert h5["grasps/qd/id"].dtype == np.int64 and h5["grasps/qd/id"].shape == (n,)
    assert h5["grasps/joint_names"] == ["left_finger_joint", "right_finger_joint"]
    assert isinstance(h5["object/file"], str) and h5["attrs"]["format"]
    with pytest.raises(ValueError, match="not a readable HDF5 file"):
        qdgrasp.read_grasps(py_dir / "grasps.csv")
    with pytest.raises(ValueError, match="not a run folder"):
        qdgrasp.read_run(py_dir / "meshes")


def test_read_grasps_any_rank_of_strings(tmp_path):
    """Strings of any rank come back whole (a 2-D array read into its first dimension's pointers
    overflowed the buffer: qdgrasp_fuzz_hdf5, session 28); a string dataset with no value reads as
    '', and attributes that are arrays of strings are left out (qdgrasp writes scalars)."""
    h5py = pytest.importorskip("h5py")
    f = tmp_path / "strings.h5"
    text = h5py.string_dtype()
    with h5py.File(f, "w") as h:
        h.create_dataset("names", data=np.array([["a", "b", "c"], ["d", "e", "f"]], dtype=object), dtype=text)
        h.create_dataset("nothing", data=h5py.Empty(text))
        h.attrs.create("list", data=np.array(["x", "y", "z"], dtype=object), dtype=text)
        h.attrs["format"] = "scalar"
    got = qdgrasp.read_grasps(f)
    assert got["names"] == ["a", "b", "c", "d", "e", "f"]
    assert got["nothing"] == ""
    assert got["attrs"] == {"format": "scalar"}


def test_stop_from_the_callback(scene, tmp_path):
    hand, mug = scene
    out = qdgrasp.run(hand, mug, "contact_rand", seed=0, out=tmp_path / "r", on_generation=lambda s: False, **SMALL)
    assert out["interrupted"] and out["stats"]["evaluations"] == 100
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["interrupted"]


def test_bad_keys_name_the_key(scene):
    hand, mug = scene
    with pytest.raises(ValueError, match="batch_sise"):
        qdgrasp.run(hand, mug, batch_sise=10)
    with pytest.raises(ValueError, match="budget"):
        qdgrasp.run(hand, mug, budget=0)


def test_coverage_as_the_program(runs, program, tmp_path):
    _, py_dir, program_dir, _ = runs
    reference = tmp_path / "reference.csv"
    other = tmp_path / "other"
    run_program(program, "run", "--object", "builtin:mug", "--method", "contact_rand", "--seed", 9, "--batch", 100,
                "--budget", 150, "--out", other)
    run_program(program, "reference", "--out", reference, other)
    mine = qdgrasp.coverage(py_dir, reference)
    theirs = json.loads(run_program(program, "coverage", "--run", py_dir, "--reference", reference).stdout)
    for key in ("reference_size", "covered", "cvg", "robust_cvg"):
        assert mine[key] == theirs[key], key
    # The same from arrays: the reference CSV's rows and the run's successful positions.
    ref_rows = np.loadtxt(reference, delimiter=",", skiprows=1, ndmin=2)
    g = qdgrasp.read_run(py_dir)
    with open(py_dir / "grasps.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["success"] == "1"]
    positions = np.array([[float(r["x"]), float(r["y"]), float(r["z"]), float(r["fitness"])] for r in rows])
    assert qdgrasp.coverage(positions, ref_rows)["covered"] == mine["covered"]
    assert g["success"].sum() == len(rows)


def test_read_dataset(program, tmp_path):
    d = tmp_path / "ds"
    run_program(program, "dataset", "--objects", "builtin:mug", "builtin:can", "--hands", "builtin:parallel",
                "--methods", "contact_rand", "--budget", 60, "--batch", 30, "--threads", 2, "--out", d)
    ds = qdgrasp.read_dataset(d)
    assert sorted(ds["grasps"]) == ["can__parallel", "mug__parallel"]
    for name, g in ds["grasps"].items():
        n = g["grasps/transforms"].shape[0]
        assert g["grasps/qd/source"].shape == (n,) and len(g["sources"]) >= 1
    assert len(ds["index"]["status"]) == 2
