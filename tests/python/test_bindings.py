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
    """A Python thread records the times of its steps while the physics runs: some fall well inside
    the evaluation, which no Python code could reach if the call held the GIL (an order, not a
    speed: the count of steps depended on how loaded the machine was, and failed under load)."""
    import time

    hand, mug = scene
    stamps, stop = [], [False]

    def tick():
        while not stop[0]:
            stamps.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    while not stamps:  # the thread runs before the evaluation starts
        time.sleep(0.001)
    genomes = np.random.default_rng(3).uniform(-1, 1, (2000, 7))  # ~0.5 s
    start = time.monotonic()
    qdgrasp.Evaluator(hand, mug).evaluate_genomes("contact_me_scs", genomes, threads=1)
    end = time.monotonic()
    stop[0] = True
    t.join()
    margin = 0.1 * (end - start)  # past the switch in and out of the call
    inside = [s for s in stamps if start + margin < s < end - margin]
    assert end - start > 0.05, "the batch was too short to tell"
    assert inside, f"no Python step in the {end - start:.2f} s the physics ran"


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
