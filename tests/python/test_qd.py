"""The QD core from Python: the same CMA-MAE run as the C++ example, archive semantics, errors."""
import os
import subprocess

import numpy as np
import pytest

from qdgrasp import qd

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python")


def test_lp_sphere_example_matches_the_cpp_example():
    """examples/python/lp_sphere.py and examples/lp_sphere_cma_mae.cpp: the same seed, the same run."""
    cpp = os.environ.get("QDGRASP_LP_EXAMPLE")
    if not cpp:
        pytest.skip("QDGRASP_LP_EXAMPLE not set (ctest sets it to the built C++ example)")
    env = dict(os.environ)
    py = subprocess.run(["python3" if not os.environ.get("QDGRASP_PYTHON") else os.environ["QDGRASP_PYTHON"],
                         os.path.join(EXAMPLES, "lp_sphere.py"), "1000"], check=True, capture_output=True, text=True,
                        env=env).stdout.splitlines()
    c = subprocess.run([cpp], check=True, capture_output=True, text=True).stdout.splitlines()
    assert py[-1] == c[-1] and py[-1].startswith("best objective")
    assert py[-2] == c[-2]  # iteration 1000: coverage and QD score


def test_archive_semantics():
    a = qd.GridArchive([10], [0.0], [1.0], solution_dim=2)
    status, value = a.add(np.array([[0, 0], [1, 1], [2, 2]], float), np.array([1.0, 2.0, 3.0]),
                          np.array([[0.05], [0.07], [0.95]]))
    # Batch insertion: the two candidates of cell 0 against the empty archive; the best wins.
    assert [qd.STATUS_NAMES[s] for s in status] == ["new", "new", "new"] and a.size == 2
    data = a.data()
    assert sorted(data["objectives"].tolist()) == [2.0, 3.0] and a.best["objective"] == 3.0
    status, _ = a.add(np.array([[5, 5]], float), np.array([1.5]), np.array([[0.01]]))
    assert qd.STATUS_NAMES[status[0]] == "not_added" and a.coverage == pytest.approx(0.2)
    with pytest.raises(ValueError, match="descriptors"):
        a.add(np.zeros((1, 2)), np.zeros(1), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="objective"):
        a.add(np.zeros((1, 2)), np.array([np.nan]), np.zeros((1, 1)))


def test_schedulers_ask_and_tell():
    lp = qd.LinearProjection(4, "rastrigin")
    b = lp.measure_bound
    for make in (lambda a: qd.map_elites(a, np.zeros(4), 20, sigma=0.5, seed=1),
                 lambda a: qd.map_elites(a, np.zeros(4), 20, variation="iso_line", seed=1),
                 lambda a: qd.random_sampling(a, -5 * np.ones(4), 5 * np.ones(4), 20, seed=1),
                 lambda a: qd.cma_me(a, np.zeros(4), emitters=2, batch_size=10, seed=1)):
        s = make(qd.GridArchive([20, 20], [-b, -b], [b, b], solution_dim=4))
        for _ in range(5):
            x = s.ask()
            assert x.shape == (s.batch_size, 4)
            s.tell(*lp.evaluate(x))
        assert s.iterations == 5 and 0 < s.archive.size <= 100
    with pytest.raises(ValueError, match="learning_rate < 1"):
        qd.cma_mae(qd.GridArchive([4, 4], [0, 0], [1, 1], solution_dim=3), np.zeros(3))
    with pytest.raises(ValueError, match="variation"):
        qd.map_elites(qd.GridArchive([4], [0], [1], solution_dim=3), np.zeros(3), 4, variation="crossover")
