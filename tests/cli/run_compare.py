"""Comparing run folders for the program's tests: grasps.csv byte for byte, stats.csv and
evaluations.csv in every column that does not measure time, and every dataset of grasps.h5 (h5py)."""
import csv
import os

import h5py
import numpy as np

# stats.csv columns that measure the machine, not the search: they differ between any two runs.
TIMING_COLUMNS = {"wall_seconds", "evaluation_seconds", "bookkeeping_seconds", "io_seconds", "cpu_seconds",
                  "new_success_cells_per_cpu_second"}


# evaluations.csv's column that measures the machine: each evaluation's wall time.
EVALUATION_TIMING_COLUMNS = {"seconds"}


def without_columns(path, columns):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name not in columns]
    return [[row[i] for i in keep] for row in rows]


def h5_datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
    return out


def same_array(a, b):
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.dtype.kind == "f":
            return np.array_equal(a, b, equal_nan=True)
        return np.array_equal(a, b)
    return a == b


def compare_h5(a, b):
    """Differences between the datasets of two HDF5 files (names, shapes, dtypes, values)."""
    da, db = h5_datasets(a), h5_datasets(b)
    problems = []
    if sorted(da) != sorted(db):
        problems.append(f"{a} vs {b}: datasets {sorted(set(da) ^ set(db))} in one only")
    for name in sorted(set(da) & set(db)):
        if not same_array(da[name], db[name]):
            problems.append(f"{a} vs {b}: dataset /{name} differs")
    return problems


def compare_runs(a, b, files=("grasps.csv",)):
    """Differences between run folders a and b (empty = the same dataset)."""
    problems = []
    for name in files:
        with open(os.path.join(a, name), "rb") as fa, open(os.path.join(b, name), "rb") as fb:
            if fa.read() != fb.read():
                problems.append(f"{name} differs between {a} and {b}")
    tables = [("stats.csv", TIMING_COLUMNS)]
    if os.path.exists(os.path.join(a, "evaluations.csv")):
        tables.append(("evaluations.csv", EVALUATION_TIMING_COLUMNS))
    for name, timing in tables:
        ta, tb = without_columns(os.path.join(a, name), timing), without_columns(os.path.join(b, name), timing)
        if ta != tb:
            first = next((i for i, (x, y) in enumerate(zip(ta, tb)) if x != y), min(len(ta), len(tb)))
            problems.append(f"{name} differs between {a} and {b} (first at row {first}; {len(ta)} vs {len(tb)} rows)")
    problems += compare_h5(os.path.join(a, "grasps.h5"), os.path.join(b, "grasps.h5"))
    return problems
