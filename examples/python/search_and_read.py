#!/usr/bin/env python3
"""A grasp search from Python and its dataset as arrays: the same run folder as `qdgrasp run`
(same seed, same files), read back, and the coverage of a reference set.

    PYTHONPATH=build/release/python python3 examples/python/search_and_read.py [out_dir] [budget]
"""
import sys

import numpy as np

import qdgrasp

out = sys.argv[1] if len(sys.argv) > 1 else "runs/python_mug"
budget = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
hand = qdgrasp.load_hand("builtin:parallel")
mug = qdgrasp.load_object("builtin:mug")


def progress(stats):
    print(f"generation {stats['generation']}: {stats['evaluations']} valid evaluations, {stats['successes']} "
          f"successes in {stats['success_cells']} cells")
    return True   # False would end the run after this generation


run = qdgrasp.run(hand, mug, "contact_me_scs", budget=budget, seed=0, out=out, on_generation=progress)
grasps = run["grasps"]
print(f"dataset: {len(grasps['id'])} grasps that reached the mug, {grasps['success'].sum()} successful, "
      f"transforms {grasps['transforms'].shape}")

back = qdgrasp.read_run(out)            # what a training script loads: grasps.h5 as arrays
assert back["transforms"].shape[0] == len(grasps["id"])
assert np.array_equal(back["success"], grasps["success"])
print(f"read back: {back['transforms'].shape[0]} transforms, {back['success'].sum()} labelled successful, "
      f"joints {back['joints'].shape} ({', '.join(back['joint_names'])})")

# Coverage of a reference set (here: the successes of the first half of the run stand for S_G).
half = grasps["success"] & (grasps["generation"] <= grasps["generation"].max() // 2)
reference = np.column_stack([grasps["mesh_poses"][half, :3], grasps["fitness"][half]])
print("coverage of the first half's successful positions:", qdgrasp.coverage(out, reference))
