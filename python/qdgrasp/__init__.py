"""qdgrasp from Python: hands, objects, priors, physics evaluation and Quality-Diversity search of
6-DoF grasps, with numpy arrays in and out (the C++ library behind it: docs/library.md; this
module: docs/python.md).

    import qdgrasp, numpy as np
    hand = qdgrasp.load_hand("builtin:parallel")
    mug = qdgrasp.load_object("builtin:mug")
    ev = qdgrasp.Evaluator(hand, mug)
    out = ev.evaluate_genomes("contact_me_scs", np.random.uniform(-1, 1, (100, 7)), threads=2)
    out["success"], out["fitness"], out["poses"]          # (100,), (100,), (100, 7)

    run = qdgrasp.run(hand, mug, "contact_me_scs", budget=1000, seed=0, out="runs/mug")
    run["grasps"]["transforms"]                           # (N, 4, 4), the same dataset as `qdgrasp run`

Entries: load_hand, load_object (Hand, Object), methods, make_prior, map_genomes, Evaluator,
run, read_run, read_grasps, read_dataset, coverage; Grasp, PriorScene, Prior and CustomEvaluator
for priors and evaluators written in Python; the QD core on its own in qdgrasp.qd.
Errors raise ValueError (bad input: the message names the file, the field and the value) or
RuntimeError; evaluation and searches release the GIL, so Python threads run them in parallel.
"""
import csv as _csv
import json as _json
import os as _os

from . import _qdgrasp
from ._qdgrasp import (  # noqa: F401
    CustomEvaluator,
    Evaluator,
    Grasp,
    Hand,
    Object,
    Prior,
    PriorScene,
    STATUS_NAMES,
    __version__,
    contact_pose,
    coverage,
    load_hand,
    load_object,
    make_prior,
    map_genomes,
    methods,
    qd,
    read_grasps,
)

__all__ = [
    "CustomEvaluator", "Evaluator", "Grasp", "Hand", "Object", "Prior", "PriorScene", "STATUS_NAMES",
    "contact_pose", "coverage", "load_hand", "load_object", "make_prior", "map_genomes", "methods", "qd", "read_dataset",
    "read_grasps", "read_run", "run",
]


def run(hand, object, method="contact_me_scs", budget=1000, seed=0, threads=0, out=None, config=None,
        on_generation=None, prior=None, engine=None, keep_dataset=True, **keys):
    """Runs a grasp search as `qdgrasp run` does and returns its dataset as arrays.

    hand, object: a Hand / Object (load_hand, load_object) or a spec string as `qdgrasp run
        --hand / --object` take them.
    method, budget (valid evaluations), seed, threads (0 = all cores; results do not depend on
        it): as the program's flags.
    out: a run folder to write exactly as `qdgrasp run --out` writes it (grasps.h5, grasps.csv,
        stats.csv, summary.json, config.yaml, ...); None writes nothing.
    config: a run configuration YAML file (a run's config.yaml) to start from.
    keys: any other key of the YAML file (docs/program.md), e.g. batch_size=100,
        reference="S_G.csv", reference_frame="com", physics="fast", dr_trials via
        protocol={"domain_randomisation": {"trials": 100}}, explore={"sigmas": [0.1]}.
    on_generation(stats: dict) -> bool | None: called after every generation (its files are
        written); return False to end the run there. Ctrl-C ends it after the generation in
        progress, with complete files, and raises KeyboardInterrupt.
    prior: a Prior (make_prior, or a Python subclass of qdgrasp.Prior) in place of the method's;
        the method's algorithm drives it.
    engine: 'bullet', 'mujoco', 'both', or a CustomEvaluator in place of the physics.

    Returns a dict: grasps (the dataset: every grasp that reached the object, as arrays: id,
    generation, genome (N, k), status, success, robust, fitness, poses (N, 7) COM frame,
    mesh_poses (N, 7) and transforms (N, 4, 4) of the hand base in the mesh-file frame, synergy,
    descriptor, joints_before, joints_after, dr_score, ...), stats (the last generation's), interrupted,
    dir, joint_names and config (the effective YAML).
    """
    overrides = dict(keys)
    overrides.update(method=method, budget=int(budget), seed=int(seed), threads=int(threads))
    hand_ref = hand if isinstance(hand, Hand) else None
    object_ref = object if isinstance(object, Object) else None
    if hand_ref is not None:
        overrides["hand"] = hand_ref.spec
    elif hand is not None:
        overrides["hand"] = str(hand)
    if object_ref is not None:
        overrides["object"] = object_ref.spec
        for key, value in object_ref.load_options.items():
            overrides.setdefault(key, value)
    elif object is not None:
        overrides["object"] = str(object)
    if isinstance(engine, str):
        overrides["engine"] = engine
    engine_arg = engine if isinstance(engine, CustomEvaluator) else None
    # JSON is YAML: the keyword arguments are read by the same parser as a config.yaml, so their
    # errors name the key and the value as the file's do.
    text = _json.dumps(overrides, default=_yaml_value)
    return _qdgrasp._run(str(config or ""), text, hand_ref, object_ref, _os.fspath(out) if out else "", prior,
                         engine_arg, on_generation, bool(keep_dataset))


def _yaml_value(value):
    import numpy as _np  # here, not at import: help(qdgrasp) needs no numpy

    if isinstance(value, _np.generic):
        return value.item()
    if isinstance(value, _np.ndarray):
        return value.tolist()
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    raise TypeError(f"qdgrasp.run: {value!r} ({type(value).__name__}) is not a configuration value")


def _read_table(path):
    """A CSV file as a dict of columns: numbers as float arrays, the rest as lists of str."""
    import numpy as _np

    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty, not a table")
    header, body = rows[0], rows[1:]
    table = {}
    for k, name in enumerate(header):
        column = [r[k] if k < len(r) else "" for r in body]
        try:
            table[name] = _np.array([float(v) if v != "" else _np.nan for v in column])
        except ValueError:
            table[name] = column
    return table


def read_run(dir):
    """Reads a run folder (of `qdgrasp run` or run(out=...)) into arrays.

    Returns a dict: grasps (read_grasps of grasps.h5: 'grasps/transforms' (N, 4, 4) in the
    exported gripper frame, 'grasps/qualities/bullet/fitness', 'grasps/qualities/flex/
    object_in_gripper' (the success label), 'grasps/configurations' (joints after closing),
    'grasps/qd/genome', ...), and the shortcuts transforms, success, fitness, joints, genome;
    stats (stats.csv by column), summary (summary.json; None while the run is incomplete),
    config (config.yaml's text). Raises ValueError naming the folder when it is not a run.
    """
    dir = _os.fspath(dir)
    h5 = _os.path.join(dir, "grasps.h5")
    if not _os.path.isfile(h5) or not _os.path.isfile(_os.path.join(dir, "config.yaml")):
        raise ValueError(f"{dir}: not a run folder (no grasps.h5 and config.yaml)")
    grasps = read_grasps(h5)
    engine = next((k.split("/")[2] for k in grasps if k.startswith("grasps/qualities/") and k.endswith("/fitness")),
                  "bullet")
    summary_file = _os.path.join(dir, "summary.json")
    summary = None
    if _os.path.isfile(summary_file):
        with open(summary_file) as f:
            summary = _json.load(f)
    with open(_os.path.join(dir, "config.yaml")) as f:
        config = f.read()
    return {
        "grasps": grasps,
        "transforms": grasps["grasps/transforms"],
        "success": grasps["grasps/qualities/flex/object_in_gripper"].astype(bool),
        "fitness": grasps[f"grasps/qualities/{engine}/fitness"],
        "joints": grasps["grasps/configurations"],
        "joint_names": grasps["grasps/joint_names"],
        "genome": grasps.get("grasps/qd/genome"),
        "stats": _read_table(_os.path.join(dir, "stats.csv")),
        "summary": summary,
        "config": config,
    }


def read_dataset(dir):
    """Reads a dataset folder of `qdgrasp dataset` into arrays.

    Returns a dict: index (index.csv by column: one row per job, its object, hand, method, seed,
    status and counts) and grasps, {"<object>__<hand>": read_grasps of the merged file
    grasps/<object>__<hand>.h5, whose 'grasps/qd/source' gives each grasp's run in 'sources'}.
    """
    dir = _os.fspath(dir)
    index = _os.path.join(dir, "index.csv")
    if not _os.path.isfile(index) or not _os.path.isfile(_os.path.join(dir, "dataset.yaml")):
        raise ValueError(f"{dir}: not a dataset folder (no dataset.yaml and index.csv)")
    merged = {}
    grasps_dir = _os.path.join(dir, "grasps")
    if _os.path.isdir(grasps_dir):
        for name in sorted(_os.listdir(grasps_dir)):
            if name.endswith(".h5"):
                merged[name[:-3]] = read_grasps(_os.path.join(grasps_dir, name))
    return {"index": _read_table(index), "grasps": merged}
