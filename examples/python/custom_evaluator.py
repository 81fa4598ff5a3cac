#!/usr/bin/env python3
"""An evaluator written in Python: a geometric stand-in for the physics that calls a grasp a
success when the hand's base ends within reach of the object's surface and robust when it is
close (the Python twin of examples/custom_evaluator.cpp's idea). It plugs in wherever the Bullet
evaluator does: Evaluator(engine=...) for batches, run(engine=...) for a search.

    PYTHONPATH=build/release/python python3 examples/python/custom_evaluator.py [budget]
"""
import sys

import numpy as np

import qdgrasp


class Reach(qdgrasp.CustomEvaluator):
    def __init__(self, hand, obj, reach=0.12):
        super().__init__("reach", hand, shakes=2)
        self.surface = obj.vertices          # (N, 3), COM frame
        self.reach = reach

    def do_evaluate(self, grasp, id):
        distance = np.min(np.linalg.norm(self.surface - grasp.pose[:3], axis=1))
        if distance < 0.01:
            return {"status": "overlap"}
        if distance > self.reach:
            return {"status": "no_contact"}
        return {"status": "grasped", "fitness": 2 if distance < self.reach / 2 else 1}


budget = int(sys.argv[1]) if len(sys.argv) > 1 else 500
hand = qdgrasp.load_hand("builtin:parallel")
mug = qdgrasp.load_object("builtin:mug")
reach = Reach(hand, mug)
ev = qdgrasp.Evaluator(hand, mug, engine=reach)
out = ev.evaluate_genomes("contact_me_scs", np.random.default_rng(0).uniform(-1, 1, (200, 7)))
names = [qdgrasp.STATUS_NAMES[s] for s in out["status"]]
print("200 contact-prior genomes:", {n: names.count(n) for n in sorted(set(names))})
run = qdgrasp.run(hand, mug, "contact_me_scs", budget=budget, seed=0, batch_size=100, engine=reach)
s = run["stats"]
print(f"a search over the Python evaluator: {s['successes']} successes ({s['robust']} robust) in {s['success_cells']} "
      f"cells from {s['evaluations']} valid evaluations, {s['wall_seconds']:.1f} s")
