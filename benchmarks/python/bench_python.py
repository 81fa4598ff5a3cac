#!/usr/bin/env python3
"""What Python costs on top of the C++ library (issue 16's figures), printed as JSON lines:

1. Batch evaluation of the same grasps from Python (qdgrasp.Evaluator.evaluate: numpy in, the
   outcome arrays out) against C++ (qdgrasp_bench_eval --poses, the evaluate_batch loop), at 1
   and 2 threads, rounds alternated so that the machine's drift falls on both alike.
2. Two Python threads, each evaluating half the batch, against one thread evaluating all of it
   (evaluation releases the GIL).
3. The cost of a call into Python per genome or evaluation: a prior and an evaluator written in
   Python (trampolines), against the built-in contact prior and the Bullet evaluator.

    PYTHONPATH=build/release/python python3 benchmarks/python/bench_python.py \\
        --bench-eval build/release/benchmarks/qdgrasp_bench_eval [--genomes 2000] [--rounds 3]
        [--hand H --object O --assets DIR]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile
import threading
import time

import numpy as np

import qdgrasp

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
p.add_argument("--bench-eval", required=True, help="the built qdgrasp_bench_eval")
p.add_argument("--genomes", type=int, default=2000)
p.add_argument("--rounds", type=int, default=3)
p.add_argument("--hand", default="builtin:parallel")
p.add_argument("--object", default="builtin:mug")
p.add_argument("--assets", default=os.environ.get("QDGRASP_ASSETS", ""))
p.add_argument("--seed", type=int, default=0)
args = p.parse_args()

hand = qdgrasp.load_hand(args.hand, args.assets)
obj = qdgrasp.load_object(args.object, args.assets)
method = "contact_me_scs"
genomes = np.random.default_rng(args.seed).uniform(-1, 1, (args.genomes, qdgrasp.make_prior(method, hand).genome_size(hand)))
mapped = qdgrasp.map_genomes(method, genomes, hand, obj, seed=args.seed)
poses, synergies = mapped["poses"][mapped["valid"]], mapped["synergy"][mapped["valid"]].astype(np.int32)
ev = qdgrasp.Evaluator(hand, obj, seed=args.seed)

work = tempfile.mkdtemp(prefix="qdgrasp_bench_python_")
table = os.path.join(work, "poses.csv")
with open(table, "w") as f:
    f.write("id,x,y,z,qx,qy,qz,qw,synergy\n")
    for i, (row, s) in enumerate(zip(poses, synergies)):
        f.write(f"{i}," + ",".join(repr(float(v)) for v in row) + f",{int(s)}\n")


def cpp_seconds(threads):
    out = subprocess.run([args.bench_eval, "--hand", args.hand, "--object", args.object, "--assets", args.assets,
                          "--poses", table, "--threads", str(threads)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])["wall_seconds"]


def python_seconds(threads):
    t0 = time.perf_counter()
    out = ev.evaluate(poses, synergies, frame="com", threads=threads)
    return time.perf_counter() - t0, out


# 1. The same poses from Python and from C++.
statuses = None
for threads in (1, 2):
    cpp, py = [], []
    for _ in range(args.rounds):
        cpp.append(cpp_seconds(threads))
        seconds, out = python_seconds(threads)
        py.append(seconds)
        statuses = statuses if statuses is not None else out["status"].copy()
        assert np.array_equal(statuses, out["status"]), "the same poses gave other outcomes"
    c, q = statistics.median(cpp), statistics.median(py)
    # Each round's C++ and Python runs are neighbours in time: their ratio cancels most of the drift.
    paired = [100.0 * (b / a - 1.0) for a, b in zip(cpp, py)]
    print(json.dumps({"figure": "batch evaluation, Python vs C++", "hand": hand.name, "object": obj.name,
                      "evaluations": len(poses), "threads": threads, "cpp_seconds": [round(x, 3) for x in cpp],
                      "python_seconds": [round(x, 3) for x in py], "cpp_median": round(c, 3),
                      "python_median": round(q, 3), "python_extra_percent_median": round(100.0 * (q / c - 1.0), 2),
                      "python_extra_percent_paired": [round(x, 2) for x in paired],
                      "python_extra_percent_paired_median": round(statistics.median(paired), 2)}))

# 2. Two Python threads at once.
t0 = time.perf_counter()
ev.evaluate(poses, synergies, frame="com", threads=1)
one = time.perf_counter() - t0
half = len(poses) // 2
parts = [(poses[:half], synergies[:half]), (poses[half:], synergies[half:])]
workers = [threading.Thread(target=ev.evaluate, args=(p_, s_, "com", 1)) for p_, s_ in parts]
t0 = time.perf_counter()
for w in workers:
    w.start()
for w in workers:
    w.join()
two = time.perf_counter() - t0
print(json.dumps({"figure": "two Python threads (threads=1 each) vs one", "evaluations": len(poses),
                  "one_thread_seconds": round(one, 3), "two_threads_seconds": round(two, 3),
                  "speedup": round(one / two, 2), "cores": os.cpu_count()}))


# 3. A call into Python per genome (prior) and per evaluation (evaluator).
def project(g, lo, hi):
    return lo + (g + 1.0) * 0.5 * (hi - lo)


class PythonContact(qdgrasp.Prior):
    def __init__(self):
        super().__init__("python_contact", genes=7)

    def do_map(self, genes, scene, hand):
        lo, hi = scene.finder_box
        point, normal = scene.contact(scene.nearest_contact([project(genes[k], lo[k], hi[k]) for k in range(3)]))
        return qdgrasp.Grasp(qdgrasp.contact_pose(point, normal, project(genes[3], 0.0, math.pi),
                                                  project(genes[4], *hand.standoff), project(genes[5], 0.0, 2 * math.pi),
                                                  project(genes[6], 0.0, 2 * math.pi), hand))


class Constant(qdgrasp.CustomEvaluator):
    def __init__(self):
        super().__init__("constant", hand)

    def do_evaluate(self, grasp, id):
        return {"status": "grasped", "fitness": 1}


def timed(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


builtin_map = min(timed(lambda: qdgrasp.map_genomes(method, genomes, hand, obj)) for _ in range(args.rounds))
python_map = min(timed(lambda: qdgrasp.map_genomes(PythonContact(), genomes, hand, obj)) for _ in range(args.rounds))
constant = qdgrasp.Evaluator(hand, obj, engine=Constant())
python_eval = min(timed(lambda: constant.evaluate(poses, synergies, "com", 1)) for _ in range(args.rounds))
bullet_eval = statistics.median(cpp_seconds(1) for _ in range(1))
n, m = len(genomes), len(poses)
# A bound on what the module adds to a batch, free of the machine's drift: evaluate() with a
# Python evaluator pays the module's whole per-evaluation work (numpy in, outcome arrays out) plus
# a call into Python per evaluation, and does no physics; against one Bullet evaluation.
print(json.dumps({"figure": "a call into Python", "genomes": n, "builtin_prior_us_per_genome": round(1e6 * builtin_map / n, 1),
                  "python_prior_us_per_genome": round(1e6 * python_map / n, 1),
                  "python_evaluator_us_per_evaluation": round(1e6 * python_eval / m, 1),
                  "bullet_us_per_evaluation": round(1e6 * bullet_eval / m, 1),
                  "module_cost_bound_percent_of_bullet": round(100.0 * python_eval / bullet_eval, 3)}))
