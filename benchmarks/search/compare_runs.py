#!/usr/bin/env python3
"""Compare qdgrasp runs on a reference set S_G at given budgets.

For every run folder (written by `qdgrasp run ... --out DIR`) and budget B (valid evaluations),
from the run's grasps.csv (its dataset: every grasp that reached the object) and stats.csv, at
the end of the first generation whose valid evaluations reach B:

  cvg      |P ∩ S_G| / |S_G|: P = rounded (numpy around(x, 2)) successful base positions found
           by then, COM frame (the seed's measure, set semantics; stats.csv's `coverage` with
           `--reference-frame com`);
  robust   the same over positions with a robust success and the fitness-2 part of S_G;
  near r   the share of S_G positions with a successful base position within r (Euclidean):
           a yardstick without cells, so that a method cannot gain by the cells it counts
           (explore keys its rules on cvg's own cells; see docs/results.md);
  wall, cpu  seconds when the run's generation reached B (stats.csv).

With --target RUN, also the wall and CPU seconds at which every other run first reached the
target run's coverage at its last budget ("time to the target's coverage").

Then, per run at its last budget, where its CPU went: successes, distinct successful positions
(new ones: each counted once), the share of them in S_G, and CPU seconds per success and per
new position. A search can only be faster per CPU-second than another by finding new positions
with fewer CPU seconds each; when every success of a run is a new position and nearly all of
them lie in S_G, its CPU per success (one close-and-shake simulation and the failures around
it) is the floor of that cost for any search that simulates what it finds (docs/results.md,
"Allegro / banana to 20,000 valid evaluations").

  python3 benchmarks/search/compare_runs.py --reference ../shared/reference_sets/panda_2f/banana.csv \\
      --budgets 2000,5000 --target runs/antipodal_rand runs/antipodal_rand runs/antipodal_explore

Only the standard library: positions are bucketed by r for the within-r search.
"""
import argparse
import csv
import itertools
import math
import os
import sys

# One rounding rule for every benchmark script: the paper suite's (protocol 11).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper"))
from paper_suite import COM_AXES, position_key  # noqa: E402


def read_reference(path):
    keys, robust, points = set(), set(), []
    with open(path) as f:
        for row in csv.DictReader(f):
            k = position_key(row)
            keys.add(k)
            if float(row["fitness"]) >= 2:
                robust.add(k)
            points.append((float(row["x"]), float(row["y"]), float(row["z"])))
    return keys, robust, points


def read_successes(run_dir):
    """[(generation, position, rounded position, robust)] of the successes, in evaluation order."""
    out = []
    with open(os.path.join(run_dir, "grasps.csv")) as f:
        for row in csv.DictReader(f):
            if row["success"] == "1":
                p = tuple(float(row[a]) for a in COM_AXES)
                out.append((int(row["generation"]), p, position_key(row, COM_AXES), int(float(row["fitness"])) >= 2))
    return out


def read_stats(run_dir):
    """[(valid evaluations, wall s, cpu s, coverage, generation)] per generation."""
    with open(os.path.join(run_dir, "stats.csv")) as f:
        return [(int(r["evaluations"]), float(r["wall_seconds"]), float(r["cpu_seconds"]),
                 float(r["coverage"]) if r["coverage"] else None, int(r["generation"])) for r in csv.DictReader(f)]


def with_coverage(stats, successes, keys):
    """stats with the coverage of every generation filled in from grasps.csv where the run had no
    --reference (stats.csv's `coverage` empty)."""
    if all(row[3] is not None for row in stats):
        return stats
    by_generation = {}
    for generation, _, k, _ in successes:
        by_generation.setdefault(generation, set()).add(k)
    found, out = set(), []
    for row in stats:
        found |= by_generation.get(row[4], set()) & keys
        out.append(row[:3] + (len(found) / len(keys),) + row[4:])
    return out


NEIGHBOURS = list(itertools.product((-1, 0, 1), repeat=3))


def near_share(reference_points, successes, r):
    """The share of reference points with a success within r: successes bucketed by r, so each
    point looks at its bucket and the 26 around it."""
    def bucket(p):
        return tuple(int(math.floor(c / r)) for c in p)

    buckets = {}
    for p in successes:
        buckets.setdefault(bucket(p), []).append(p)

    def near(q):
        b = bucket(q)
        candidates = (p for d in NEIGHBOURS for p in buckets.get(tuple(x + y for x, y in zip(b, d)), ()))
        return any(math.dist(p, q) <= r for p in candidates)

    return sum(near(q) for q in reference_points) / max(len(reference_points), 1)


def at_budget(stats, budget):
    """The first generation whose valid evaluations reach `budget` (None if the run stopped before)."""
    for row in stats:
        if row[0] >= budget:
            return row
    return None


def last_reached(stats, budgets):
    """(budget, row) for the largest of `budgets` the run reached, or (None, None)."""
    return next(((b, row) for b, row in ((b, at_budget(stats, b)) for b in sorted(budgets, reverse=True)) if row),
                (None, None))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run folders")
    ap.add_argument("--reference", required=True, help="S_G CSV (x,y,z,fitness; COM frame)")
    ap.add_argument("--budgets", default="2000,5000,20000", help="valid evaluations, comma-separated")
    ap.add_argument("--radii", default="0.0075,0.01", help="m, comma-separated, for the 'near r' columns")
    ap.add_argument("--target", help="a run folder: time for the others to reach its coverage at its last budget")
    args = ap.parse_args()
    args.budgets = [int(b) for b in args.budgets.split(",")]
    args.radii = [float(r) for r in args.radii.split(",")]

    keys, robust_keys, points = read_reference(args.reference)
    print("S_G: %s, %d positions (%d robust)" % (args.reference, len(keys), len(robust_keys)))
    print("| run | budget (valid evaluations at the generation's end) | cvg | robust cvg | %s | successes | wall s | cpu s |"
          % " | ".join("near %.1f mm" % (1000 * r) for r in args.radii))
    print("|---|---|---|---|%s---|---|---|" % ("---|" * len(args.radii)))
    # Each run's files are read once: grasps.csv holds up to a row per valid evaluation.
    runs = {}
    for run in args.runs:
        successes = read_successes(run)
        runs[run] = (successes, with_coverage(read_stats(run), successes, keys))
    for run, (successes, stats) in runs.items():
        for budget in args.budgets:
            row = at_budget(stats, budget)
            if row is None:
                continue
            upto = [s for s in successes if s[0] <= row[4]]
            found = {k for _, _, k, _ in upto}
            found_robust = {k for _, _, k, robust in upto if robust}
            near = [near_share(points, [p for _, p, _, _ in upto], r) for r in args.radii]
            print("| %s | %d (%d) | %.3f | %.3f | %s | %d | %.0f | %.0f |"
                  % (os.path.basename(os.path.normpath(run)), budget, row[0], len(found & keys) / len(keys),
                     len(found_robust & robust_keys) / max(len(robust_keys), 1),
                     " | ".join("%.3f" % v for v in near), len(upto), row[1], row[2]))
    if args.target:
        target_stats = runs[args.target][1] if args.target in runs else \
            with_coverage(read_stats(args.target), read_successes(args.target), keys)
        last, goal = last_reached(target_stats, args.budgets)
        if goal is None:
            sys.exit("--target %s: the run reached none of the budgets" % args.target)
        print("\nTime to %s's coverage at %d valid evaluations (cvg %.3f, stats.csv: %.0f s wall, %.0f s CPU):"
              % (os.path.basename(os.path.normpath(args.target)), last, goal[3], goal[1], goal[2]))
        for run, (_, stats) in runs.items():
            hit = next((r for r in stats if r[3] >= goal[3]), None)
            name = os.path.basename(os.path.normpath(run))
            if hit is None:
                print("- %s: not reached" % name)
            else:
                print("- %s: at %d valid evaluations, %.0f s wall (%.2fx sooner), %.0f s CPU (%.2fx sooner)"
                      % (name, hit[0], hit[1], goal[1] / hit[1], hit[2], goal[2] / hit[2]))
    print("\nWhere the CPU went (each run at its last budget):")
    print("| run | valid evaluations | successes | new positions (duplicates) | in S_G | cpu s per success | cpu s per new position |")
    print("|---|---|---|---|---|---|---|")
    for run, (successes, stats) in runs.items():
        row = last_reached(stats, args.budgets)[1] or stats[-1]
        upto = [s for s in successes if s[0] <= row[4]]
        if not upto:
            continue
        found = {k for _, _, k, _ in upto}
        print("| %s | %d | %d | %d (%.1f%%) | %.1f%% | %.3f | %.3f |"
              % (os.path.basename(os.path.normpath(run)), row[0], len(upto), len(found),
                 100.0 * (1 - len(found) / len(upto)), 100.0 * len(found & keys) / len(found),
                 row[2] / len(upto), row[2] / len(found)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
