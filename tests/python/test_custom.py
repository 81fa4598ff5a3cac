"""Priors and evaluators written in Python, used by map_genomes, Evaluator and the search."""
import math

import numpy as np
import pytest

import qdgrasp


def project(g, lo, hi):
    return lo + (g + 1.0) * 0.5 * (hi - lo)


class Contactish(qdgrasp.Prior):
    """The contact prior's formula from Python (x_f, y_f, z_f, nu, d, xi, omega): nearest S_c point."""

    def __init__(self):
        super().__init__("python_contact", genes=7)
        self.calls = 0

    def do_map(self, genes, scene, hand):
        self.calls += 1
        lo, hi = scene.finder_box
        point, normal = scene.contact(scene.nearest_contact([project(genes[k], lo[k], hi[k]) for k in range(3)]))
        nu, d = project(genes[3], 0.0, math.pi), project(genes[4], *hand.standoff)
        xi, omega = project(genes[5], 0.0, 2 * math.pi), project(genes[6], 0.0, 2 * math.pi)
        if genes[0] > 0.9:
            return "python_contact: gene 0 above 0.9"
        return qdgrasp.Grasp(qdgrasp.contact_pose(point, normal, nu, d, xi, omega, hand))


def test_python_prior_maps_like_a_prior(scene):
    hand, mug = scene
    prior = Contactish()
    assert prior.genome_size(hand) == 7 + hand.closing_genes and prior.name == "python_contact"
    genomes = np.random.default_rng(1).uniform(-1, 1, (50, prior.genome_size(hand)))
    out = qdgrasp.map_genomes(prior, genomes, hand, mug)
    assert prior.calls == 50
    assert out["valid"].tolist() == (genomes[:, 0] <= 0.9).tolist()
    assert all(r == "python_contact: gene 0 above 0.9" for r, v in zip(out["reason"], out["valid"]) if not v)
    assert np.allclose(np.linalg.norm(out["poses"][:, 3:], axis=1), 1.0)
    with pytest.raises(ValueError, match="genomes"):
        qdgrasp.map_genomes(prior, genomes[:, :5], hand, mug)


def test_python_prior_drives_a_search(scene):
    hand, mug = scene
    prior = Contactish()
    out = qdgrasp.run(hand, mug, "contact_me_scs", seed=0, budget=150, batch_size=50, threads=2, prior=prior)
    assert out["stats"]["evaluations"] == 200 and prior.calls >= out["stats"]["evaluations_all"]
    assert out["stats"]["successes"] > 0
    # Deterministic: the same seed and prior, the same dataset, whatever the thread count.
    again = qdgrasp.run(hand, mug, "contact_me_scs", seed=0, budget=150, batch_size=50, threads=1, prior=Contactish())
    assert np.array_equal(again["grasps"]["genome"], out["grasps"]["genome"])
    assert np.array_equal(again["grasps"]["fitness"], out["grasps"]["fitness"])


def test_errors_in_a_python_prior_reach_the_caller(scene):
    hand, mug = scene

    class Broken(qdgrasp.Prior):
        def __init__(self):
            super().__init__("broken", genes=2)

        def do_map(self, genes, scene, hand):
            raise KeyError("no such contact")

    class Wrong(qdgrasp.Prior):
        def __init__(self):
            super().__init__("wrong", genes=2)

        def do_map(self, genes, scene, hand):
            return 42

    with pytest.raises(KeyError, match="no such contact"):
        qdgrasp.run(hand, mug, budget=10, batch_size=10, prior=Broken())
    with pytest.raises(ValueError, match="must return a qdgrasp.Grasp"):
        qdgrasp.map_genomes(Wrong(), np.zeros((1, 2 + hand.closing_genes)), hand, mug)


class Height(qdgrasp.CustomEvaluator):
    """A success when the base is above the COM, robust when well above: easy to check."""

    def __init__(self, hand):
        super().__init__("height", hand, shakes=2)

    def do_evaluate(self, grasp, id):
        z = grasp.pose[2]
        if z < 0:
            return {"status": "no_contact"}
        return {"status": "grasped", "fitness": 2 if z > 0.05 else 1, "joints_after": [0.01, 0.01], "steps": 7}


def test_python_evaluator_in_batches(scene):
    hand, mug = scene
    ev = qdgrasp.Evaluator(hand, mug, engine=Height(hand))
    poses = np.array([[0, 0, z, 0, 0, 0, 1] for z in (-0.1, 0.02, 0.2)], dtype=float)
    out = ev.evaluate(poses, threads=2)
    assert [qdgrasp.STATUS_NAMES[s] for s in out["status"]] == ["no_contact", "grasped", "grasped"]
    assert out["fitness"].tolist() == [0, 1, 2] and out["robust"].tolist() == [False, False, True]
    assert out["steps"].tolist() == [0, 7, 7] and np.isnan(out["joints_after"][0]).all()
    assert np.allclose(out["descriptor"], poses[:, :3])


def test_python_evaluator_drives_a_search(scene, tmp_path):
    hand, mug = scene
    out = qdgrasp.run(hand, mug, "contact_me_scs", seed=0, budget=100, batch_size=50, engine=Height(hand),
                      out=tmp_path / "r")
    g = out["grasps"]
    assert g["success"].tolist() == (g["poses"][:, 2] >= 0).tolist()
    back = qdgrasp.read_run(tmp_path / "r")
    assert np.array_equal(back["success"], g["success"])
    assert "grasps/qualities/height/fitness" in back["grasps"]


def test_python_evaluator_errors(scene):
    hand, mug = scene

    class Bad(qdgrasp.CustomEvaluator):
        def __init__(self, result):
            super().__init__("bad", hand)
            self.result = result

        def do_evaluate(self, grasp, id):
            return self.result

    pose = np.array([[0, 0, 0.1, 0, 0, 0, 1.0]])
    for result, message in (({"status": "held"}, "status 'held'"), ({"fitnes": 1}, "unknown key 'fitnes'"),
                            ({"status": "grasped", "fitness": 3}, r"fitness 3 outside \[0, shakes = 2\]"),
                            ([], "must return a dict")):
        with pytest.raises((ValueError, RuntimeError), match=message):
            qdgrasp.Evaluator(hand, mug, engine=Bad(result)).evaluate(pose)
