#!/usr/bin/env python3
"""A prior written in Python: "top-down" grasps that always approach from above, with genes for
the contact point (x_f, y_f, z_f), the standoff d and the roll omega (the Python twin of
examples/custom_prior.cpp). The search calls do_map for every genome it proposes, so the prior
drives a real QD run: prior=TopDown() in place of the method's.

    PYTHONPATH=build/release/python python3 examples/python/custom_prior.py [budget]
"""
import math
import sys

import numpy as np

import qdgrasp


def project(gene, low, high):
    """A gene in [-1, 1] onto [low, high] (prior/genome.hpp's project)."""
    return low + (gene + 1.0) * 0.5 * (high - low)


class TopDown(qdgrasp.Prior):
    def __init__(self):
        super().__init__("top_down", genes=5)

    def do_map(self, genes, scene, hand):
        lower, upper = scene.finder_box
        target = [project(genes[k], lower[k], upper[k]) for k in range(3)]
        point, normal = scene.contact(scene.nearest_contact(target))
        if normal[2] < 0.5:
            return "top_down: the nearest contact does not face up"   # no grasp, and why
        d = project(genes[3], *hand.standoff)
        omega = project(genes[4], 0.0, 2.0 * math.pi)
        grasp = qdgrasp.Grasp(qdgrasp.contact_pose(point, [0, 0, 1], 0.0, d, 0.0, omega, hand))
        grasp.contact, grasp.normal, grasp.nu, grasp.d, grasp.omega = point, [0, 0, 1], 0.0, d, omega
        return grasp


budget = int(sys.argv[1]) if len(sys.argv) > 1 else 500
hand = qdgrasp.load_hand("builtin:parallel")
can = qdgrasp.load_object("builtin:can")
prior = TopDown()
genomes = np.random.default_rng(7).uniform(-1, 1, (1000, prior.genome_size(hand)))
mapped = qdgrasp.map_genomes(prior, genomes, hand, can, seed=7)
print(f"{prior.name} prior: {mapped['valid'].sum()} of 1000 genomes give a grasp (the rest target the sides or bottom)")

run = qdgrasp.run(hand, can, "contact_me_scs", budget=budget, seed=0, threads=2, batch_size=100, prior=prior)
s = run["stats"]
print(f"MAP-Elites (success-first) over the top-down prior: {s['successes']} successes ({s['robust']} robust) in "
      f"{s['success_cells']} cells from {s['evaluations']} valid evaluations, {s['wall_seconds']:.1f} s")
approach = run["grasps"]["poses"][run["grasps"]["success"]]
print(f"every success comes from above: lowest base height {approach[:, 2].min():.3f} m above the COM")
