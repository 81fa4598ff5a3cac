"""The Python module's batch evaluation: shapes and dtypes, errors as exceptions with the library's
messages, evaluation without the GIL, and the same outcomes as the C++ evaluator through
`qdgrasp evaluate --genomes` (run by ctest with PYTHONPATH=<build>/python)."""
import threading

import numpy as np
import pytest

import qdgrasp


def test_shapes_and_dtypes(scene):
    hand, mug = scene
    genomes = np.random.default_rng(0).uniform(-1, 1, (40, 7))
    out = qdgrasp.Evaluator(hand, mug).evaluate_genomes("contact_me_scs", genomes, threads=2)
    assert out["poses"].shape == (40, 7) and out["poses"].dtype == np.float64
    assert out["joints_after"].shape == (40, hand.dof)
    assert out["success"].dtype == np.bool_ and out["fitness"].dtype == np.int32
    assert out["status"].dtype == np.int8 and set(out["status"]) <= set(range(len(qdgrasp.STATUS_NAMES)))


def test_errors_carry_the_message(scene):
    hand, mug = scene
    with pytest.raises(ValueError, match=r"expected an \(N, 7\) array"):
        qdgrasp.Evaluator(hand, mug).evaluate(np.zeros((3, 6)))
    with pytest.raises(ValueError, match="nope.obj"):  # InvalidArgument: a ValueError
        qdgrasp.load_object("/nope.obj")


def test_evaluation_releases_the_gil(scene):
    hand, mug = scene
    ticks, stop = [0], [False]

    def tick():
        while not stop[0]:
            ticks[0] += 1

    t = threading.Thread(target=tick)
    t.start()
    before = ticks[0]
    qdgrasp.Evaluator(hand, mug).evaluate_genomes("contact_me_scs", np.zeros((20, 7)), threads=1)
    during = ticks[0] - before
    stop[0] = True
    t.join()
    assert during > 1000  # the counting thread ran while the physics did


def test_two_python_threads_evaluate_at_once(scene):
    """While one Python thread's long batch runs in the physics, another thread's short batch
    starts and finishes: neither holds the GIL while it simulates (an order, not a timing)."""
    import time

    hand, mug = scene
    ev = qdgrasp.Evaluator(hand, mug)
    genomes = np.random.default_rng(5).uniform(-1, 1, (400, 7))
    ends = {}

    def long_batch():
        ev.evaluate_genomes("contact_me_scs", genomes, threads=1)
        ends["long"] = time.monotonic()

    t = threading.Thread(target=long_batch)
    t.start()
    time.sleep(0.2)  # the long batch is in the physics by now
    ev.evaluate_genomes("contact_me_scs", genomes[:5], threads=1)
    ends["short"] = time.monotonic()
    t.join()
    assert ends["short"] < ends["long"]


def test_same_outcomes_as_the_program(scene, tmp_path):
    """The module and `qdgrasp evaluate --genomes` (the C++ program) on the same genomes and seed."""
    import csv
    import os
    import subprocess

    program = os.environ.get("QDGRASP_PROGRAM")
    if not program:
        pytest.skip("QDGRASP_PROGRAM not set (ctest sets it to the built qdgrasp)")
    hand, mug = scene
    genomes = np.random.default_rng(7).uniform(-1, 1, (60, 7))
    table = tmp_path / "genomes.csv"
    with open(table, "w") as f:
        f.write("id," + ",".join(f"g{i}" for i in range(7)) + "\n")
        for i, g in enumerate(genomes):
            f.write(f"{i}," + ",".join(repr(float(x)) for x in g) + "\n")
    out = tmp_path / "out.csv"
    subprocess.run([program, "evaluate", "--genomes", str(table), "--method", "contact_me_scs", "--seed", "3",
                    "--threads", "2", "--out", str(out)], check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    mine = qdgrasp.Evaluator(hand, mug, seed=3).evaluate_genomes("contact_me_scs", genomes, threads=1)
    assert len(rows) == 60
    status = [qdgrasp.STATUS_NAMES[s] for s in mine["status"]]
    assert status == [r["status"] for r in rows]
    assert [int(r["fitness"] or 0) for r in rows] == [int(x) if v else 0 for x, v in zip(mine["fitness"], mine["valid"])]
