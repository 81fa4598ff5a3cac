#!/usr/bin/env python3
"""The paper's experiments as one benchmark driver, calling the `qdgrasp` program.

For every (hand, object) it
  1. builds a reference set S_G the way the paper did (long runs of me_scs and approach_me_scs,
     merged with `qdgrasp reference`), or reuses one given with --reference-dir;
  2. runs every method for several seeds with `--reference`, so each run's stats.csv holds
     cvg(G) after every generation; the random schemes with fresh genomes and / or with the
     seed's loop (--random-baseline; `qdgrasp run --seed-random-baseline`);
  3. writes the curves of cvg(G) against valid evaluations (mean and spread over seeds; the
     paper's Fig. 4 per hand, Fig. 5 the prior comparison), the same against wall time (fig4t,
     what a user waits for), the nu histograms of successful
     contact_me_scs, contact_cma_mae and contact_rand grasps per hand (Fig. 6) and the
     per-method heat maps (Fig. 7);
  4. writes results.md: every method of a (hand, object) read at one count of valid
     evaluations against S_G and a pooled S_G, wall times, evaluations per second, what the
     evaluations bought, the wall seconds to given coverages of the seed's S_G, the machine,
     and the paper's four findings checked against the numbers
     (--results publishes it with its figures, keeping the page's hand-written analysis).

Presets: --quick (Panda and Allegro, two objects, 3 seeds, a reduced budget; 24 minutes on 2
cores with both random-baseline loops, about 21.5 with --random-baseline fresh) and --paper (4 hands, the paper's objects that are available, 5 seeds, 100k
evaluations). Python 3 standard library and gnuplot only.
"""
import argparse
import csv
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time

METHODS = ["contact_rand", "approach_rand", "antipodal_rand", "me_rand", "me_scs", "contact_me_scs",
           "approach_me_scs", "antipodal_me_scs", "contact_cma_mae", "approach_cma_mae", "cma_mae",
           # qdgrasp's own (docs/qd-core.md "Explore")
           "contact_explore", "approach_explore", "antipodal_explore", "mixture_explore"]
RANDOM_SCHEMES = ["contact_rand", "approach_rand", "antipodal_rand"]
SEED_LOOP = "_seedloop"  # label suffix of a random scheme run with the seed's loop (protocol 14.10)
TWO_FINGER = {"panda_2f", "robotiq_2f", "builtin:parallel"}  # antipodal needs a parallel gripper

PRESETS = {
    # Budgets are valid evaluations; batch is the population / offspring size.
    "quick": {"hands": ["panda_2f", "allegro"], "objects": ["banana", "bowl"], "seeds": 3,
              "budget": {"panda_2f": 400, "allegro": 150}, "batch": 50, "reference_budget": 5,
              "random_baseline": "both"},
    "paper": {"hands": ["panda_2f", "bh280", "allegro", "shadow"],
              "objects": ["banana", "bowl", "cracker_box", "rubiks_cube", "tennis_ball", "chips_can"],
              "seeds": 5, "budget": 100000, "batch": 500, "reference_budget": 10, "random_baseline": "both"},
}


def run(cmd, log):
    with open(log, "w") as out:
        return subprocess.call(cmd, stdout=out, stderr=subprocess.STDOUT)


def read_stats(run_dir):
    """(generation, valid evaluations, cvg(G)) after every generation of a run."""
    with open(os.path.join(run_dir, "stats.csv")) as f:
        return [(int(r["generation"]), int(r["evaluations"]), float(r["coverage"]) if r["coverage"] else 0.0)
                for r in csv.DictReader(f)]


def read_walls(run_dir):
    """Wall seconds of the run after every generation: {generation: seconds}."""
    with open(os.path.join(run_dir, "stats.csv")) as f:
        return {int(r["generation"]): float(r["wall_seconds"]) for r in csv.DictReader(f)}


def mean_curve(runs):
    """Mean and sd over seeds of step curves [(x, value)], on the union of their x: [(x, mean, sd)]."""
    grid = sorted({x for run_ in runs for x, _ in run_})
    out = []
    for x in grid:
        values = [coverage_at(run_, x) for run_ in runs]
        out.append((x, statistics.mean(values), statistics.pstdev(values)))
    return out


def time_to(curve_in_time, level):
    """Wall seconds at which a [(seconds, cvg)] curve first reaches `level`, None if never."""
    for t, v in curve_in_time:
        if v >= level:
            return t
    return None


TIME_LEVELS = (0.01, 0.02, 0.05, 0.10, 0.20, 0.30)  # coverages of the seed's S_G for the time-to-coverage table


def interpolate(points, x):
    """A curve [(evaluations, value)] read at x evaluations, linearly between generations (from
    (0, 0)). Methods end their last generation at different counts (CMA-MAE asks 540 at a time),
    so the table compares them at one count, as the paper's curves do."""
    previous = (0, 0.0)
    for e, v in points:
        if e >= x:
            if e == previous[0]:
                return v
            return previous[1] + (v - previous[1]) * (x - previous[0]) / (e - previous[0])
        previous = (e, v)
    return previous[1]


def coverage_at(points, x):
    """Coverage after the last generation with at most x valid evaluations (step curve)."""
    best = 0.0
    for evaluations, cvg in points:
        if evaluations <= x:
            best = cvg
    return best


def position_key(row, axes=("x", "y", "z")):
    """A CSV row's x, y, z rounded as protocol 11 does (numpy around(., 2): half to even)."""
    return tuple(round(float(row[a]) * 100) for a in axes)


COM_AXES = ("com_x", "com_y", "com_z")  # grasps.csv's COM-frame position: the frame of the seed's S_G


def profile(run_dir):
    """What a run's evaluations bought, from one read of its grasps.csv (every grasp that reached
    the object): the rounded positions of its successes per generation, their nu, the number of
    successes, of rows and of distinct genomes among the rows."""
    by_generation, com_by_generation, nus, successes, rows, genomes = {}, {}, [], 0, 0, set()
    with open(os.path.join(run_dir, "grasps.csv")) as f:
        for r in csv.DictReader(f):
            rows += 1
            genomes.add(tuple(v for k, v in r.items() if k.startswith("gene_")))
            if r["success"] == "1":
                successes += 1
                by_generation.setdefault(int(r["generation"]), set()).add(position_key(r))
                com_by_generation.setdefault(int(r["generation"]), set()).add(position_key(r, COM_AXES))
                if r["nu"]:
                    nus.append(float(r["nu"]))
    return {"keys": set().union(*by_generation.values()), "by_generation": by_generation,
            "com_by_generation": com_by_generation, "nus": nus,
            "successes": successes, "rows": rows, "distinct": len(genomes)}


def complete(run_dir, method, seed, budget):
    """A finished, uninterrupted run of this method, seed and budget (for --resume)."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return False
    return (summary.get("method") == method and summary.get("seed") == seed and summary.get("budget") == budget
            and not summary.get("interrupted", True))


def reference_keys(path):
    with open(path) as f:
        return {position_key(r) for r in csv.DictReader(f)}


def curve_against(profile_, points, reference, key="by_generation"):
    """cvg of a fixed reference after every generation of a run: [(valid evaluations, cvg)]."""
    found, curve = set(), []
    for generation, e, _ in points:
        found |= profile_[key].get(generation, set())
        curve.append((e, len(found & reference) / max(len(reference), 1)))
    return curve


def variants(method, mode):
    """(label, method, extra qdgrasp flags): random schemes with fresh genomes and / or the seed's loop."""
    if method not in RANDOM_SCHEMES:
        return [(method, method, [])]
    out = []
    if mode in ("fresh", "both"):
        out.append((method, method, []))
    if mode in ("seed", "both"):
        out.append((method + SEED_LOOP, method, ["--seed-random-baseline"]))
    return out


def gnuplot(script, path):
    with open(path, "w") as f:
        f.write(script)
    if shutil.which("gnuplot"):
        subprocess.call(["gnuplot", path])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true", help="the small-machine preset, about 24 minutes on 2 cores (default)")
    group.add_argument("--paper", action="store_true", help="the paper's budgets")
    ap.add_argument("--qdgrasp", default="build/release/examples/qdgrasp", help="the qdgrasp program")
    ap.add_argument("--assets", default="../shared/assets")
    ap.add_argument("--out", default="build/paper", help="runs, curves and results.md go here")
    ap.add_argument("--reference-dir", help="reuse <dir>/<hand>/<object>/reference.csv")
    ap.add_argument("--seed-references", default="../shared/reference_sets",
                    help="the seed's published S_G, <dir>/<hand>/<object>.csv in the COM frame: a third yardstick")
    ap.add_argument("--hands", nargs="+")
    ap.add_argument("--objects", nargs="+")
    ap.add_argument("--methods", nargs="+", default=METHODS)
    ap.add_argument("--seeds", type=int)
    ap.add_argument("--budget", type=int, help="valid evaluations per run (overrides the preset)")
    ap.add_argument("--batch", type=int)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--random-baseline", choices=["fresh", "seed", "both"],
                    help="random schemes with fresh genomes (our default), with the seed's loop "
                         "(generation 1 repeated, invalids replaced by duplicates: qdgrasp run "
                         "--seed-random-baseline), or both (default: the preset's)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the runs already complete in --out (same method, seed and budget), run the rest")
    ap.add_argument("--results", help="also copy results.md here (e.g. docs/results.md)")
    args = ap.parse_args()
    preset = dict(PRESETS["paper" if args.paper else "quick"])
    hands = args.hands or preset["hands"]
    objects = [o for o in (args.objects or preset["objects"])
               if o.startswith("builtin:") or os.path.isdir(os.path.join(args.assets, "objects", o))]
    seeds = args.seeds or preset["seeds"]
    batch = args.batch or preset["batch"]

    def budget_of(hand):
        if args.budget:
            return args.budget
        b = preset["budget"]
        return b[hand] if isinstance(b, dict) else b

    os.makedirs(args.out, exist_ok=True)
    started = time.time()
    run_seconds = [0.0]  # the runs' own wall times (reference runs included), kept across --resume

    def add_run_time(run_dir):
        with open(os.path.join(run_dir, "summary.json")) as f:
            run_seconds[0] += json.load(f)["wall_seconds"]
    table = []   # rows of the results table
    curves = {}  # (hand, object, method) -> [(x, mean, sd)]
    time_curves = {}  # the same against wall seconds
    # nu of successful grasps per (hand, object, method); contact_rand, the same prior without
    # optimisation, tells what physics alone selects.
    NU_METHODS = ("contact_me_scs", "contact_cma_mae", "contact_rand")
    nus = {}
    for hand in hands:
        for obj in objects:
            base = os.path.join(args.out, hand.replace(":", "_"), obj.replace(":", "_"))
            os.makedirs(base, exist_ok=True)
            common = [args.qdgrasp, "run", "--hand", hand, "--object", obj, "--assets", args.assets,
                      "--batch", str(batch), "--threads", str(args.threads)]
            # 1. The reference set S_G.
            reference = os.path.join(base, "reference.csv")
            if args.reference_dir:
                shutil.copy(os.path.join(args.reference_dir, hand.replace(":", "_"), obj.replace(":", "_"),
                                         "reference.csv"), reference)
            else:
                ref_runs = []
                for k, method in enumerate(["me_scs", "approach_me_scs"]):
                    out = os.path.join(base, "reference_runs", method)
                    os.makedirs(os.path.dirname(out), exist_ok=True)
                    ref_budget = preset["reference_budget"] * budget_of(hand)
                    if not (args.resume and complete(out, method, 1000 + k, ref_budget)):
                        code = run(common + ["--method", method, "--seed", str(1000 + k), "--out", out,
                                             "--budget", str(ref_budget)], out + ".log")
                        if code != 0:
                            sys.exit("reference run failed: see %s.log" % out)
                    ref_runs.append(out)
                    add_run_time(out)
                subprocess.check_call([args.qdgrasp, "reference", "--out", reference] + ref_runs,
                                      stdout=subprocess.DEVNULL)
            # 2. Every method, every seed.
            methods = [v for m in args.methods if "antipodal" not in m or hand in TWO_FINGER
                       for v in variants(m, args.random_baseline or preset["random_baseline"])]
            pair_rows = []
            for label, method, flags in methods:
                finals, walls, rates, points, profiles, valid, gen_walls = [], [], [], [], [], [], []
                for seed in range(seeds):
                    out = os.path.join(base, label, "seed%d" % seed)
                    os.makedirs(os.path.dirname(out), exist_ok=True)
                    if not (args.resume and complete(out, method, seed, budget_of(hand))):
                        code = run(common + flags + ["--method", method, "--seed", str(seed), "--out", out,
                                                     "--budget", str(budget_of(hand)), "--reference", reference],
                                   out + ".log")
                        if code != 0:
                            sys.exit("run failed: see %s.log" % out)
                    with open(os.path.join(out, "summary.json")) as f:
                        summary = json.load(f)
                    finals.append(summary["coverage"] or 0.0)
                    walls.append(summary["wall_seconds"])
                    run_seconds[0] += summary["wall_seconds"]
                    rates.append(summary["evaluations_all"] / max(summary["wall_seconds"], 1e-9))
                    valid.append(summary["evaluations"])
                    points.append(read_stats(out))
                    gen_walls.append(read_walls(out))
                    profiles.append(profile(out))
                    if label in NU_METHODS:
                        nus.setdefault((hand, obj, label), []).extend(profiles[-1]["nus"])
                curves[(hand, obj, label)] = mean_curve([[(e, v) for _, e, v in p] for p in points])
                # The same coverage against wall time: what a user waits for.
                time_curves[(hand, obj, label)] = mean_curve(
                    [[(w[g], v) for g, _, v in p] for p, w in zip(points, gen_walls)])
                table.append({"hand": hand, "object": obj, "method": label, "cvg_mean": statistics.mean(finals),
                              "cvg_sd": statistics.pstdev(finals), "wall": statistics.mean(walls),
                              "evals_per_s": statistics.mean(rates), "seeds": seeds, "budget": budget_of(hand),
                              "profiles": profiles, "valid": valid, "points": points, "gen_walls": gen_walls})
                pair_rows.append(table[-1])
                heat = os.path.join(base, label, "seed0", "heatmap.png")
                if os.path.isfile(heat):
                    shutil.copy(heat, os.path.join(base, "fig7_heatmap_%s.png" % label))
                print("%-10s %-12s %-24s cvg %.3f +- %.3f  (%.0f s per run)" %
                      (hand, obj, label, table[-1]["cvg_mean"], table[-1]["cvg_sd"], table[-1]["wall"]), flush=True)
            # A second yardstick: the pooled reference, S_G united with every success of every run of
            # this pair, so a method is not judged only against what me_scs / approach_me_scs found.
            pooled = reference_keys(reference).union(*[p["keys"] for row in pair_rows for p in row["profiles"]])
            seed_csv = os.path.join(args.seed_references, hand, obj + ".csv")
            seed_reference = reference_keys(seed_csv) if os.path.isfile(seed_csv) else None
            at = min(n for row in pair_rows for n in row["valid"])  # one evaluation count for every method
            for row in pair_rows:
                profiles, points, gen_walls = row.pop("profiles"), row.pop("points"), row.pop("gen_walls")
                values = [interpolate([(e, v) for _, e, v in p], at) for p in points]
                row["cvg_mean"], row["cvg_sd"], row["at"] = statistics.mean(values), statistics.pstdev(values), at
                values = [interpolate(curve_against(prof, pts, pooled), at) for prof, pts in zip(profiles, points)]
                row["pooled_mean"], row["pooled_sd"] = statistics.mean(values), statistics.pstdev(values)
                row["pooled_size"] = len(pooled)
                # A third yardstick: the seed's own published S_G (COM frame), when there is one.
                if seed_reference:
                    values = [interpolate(curve_against(prof, pts, seed_reference, "com_by_generation"), at)
                              for prof, pts in zip(profiles, points)]
                    row["seed_mean"], row["seed_sd"] = statistics.mean(values), statistics.pstdev(values)
                    row["seed_size"] = len(seed_reference)
                    # Time to coverage of the seed's S_G: wall seconds per seed to reach each level.
                    in_time = [[(w[g], c) for (g, _, _), (_, c) in
                                zip(pts, curve_against(prof, pts, seed_reference, "com_by_generation"))]
                               for prof, pts, w in zip(profiles, points, gen_walls)]
                    row["time_to"] = {level: [time_to(c, level) for c in in_time] for level in TIME_LEVELS}
                # Per valid evaluation: successes, new successful positions; duplicates among the
                # grasps that reached the object (the seed's random-baseline loop makes them).
                row["success_rate"] = statistics.mean(p["successes"] / max(n, 1) for p, n in zip(profiles, row["valid"]))
                row["positions_per_k"] = statistics.mean(1000 * len(p["keys"]) / max(n, 1)
                                                         for p, n in zip(profiles, row["valid"]))
                row["duplicates"] = statistics.mean(1 - p["distinct"] / max(p["rows"], 1) for p in profiles)

    # 3. Figures.
    figures = os.path.join(args.out, "figures")
    os.makedirs(figures, exist_ok=True)
    for hand in hands:
        for obj in objects:
            keys = [k for k in curves if k[0] == hand and k[1] == obj]
            if not keys:
                continue
            name = "%s_%s" % (hand.replace(":", "_"), obj.replace(":", "_"))

            def data_files(table_, suffix, style):
                """One gnuplot data file per method of this pair (x, mean, sd); their plot clauses."""
                out = []
                for k in keys:
                    dat = os.path.join(figures, "%s_%s%s.dat" % (name, k[2], suffix))
                    with open(dat, "w") as f:
                        for x, m, sd in table_[k]:
                            f.write("%.3f %.6f %.6f\n" % (x, m, sd))
                    out.append("'%s' %s title '%s'" % (dat, style, k[2]))
                return out
            plots = data_files(curves, "", "using 1:2:3 with yerrorlines")
            time_plots = data_files(time_curves, "_wall", "using 1:2 with lines")
            gnuplot("set terminal pngcairo size 1000,650\nset output '%s'\nset title '%s: cvg(G) vs wall time "
                    "(mean over %d seeds)' noenhanced\nset xlabel 'wall seconds'\nset ylabel 'cvg(G)'\n"
                    "set key outside right noenhanced\nset grid\nplot %s\n" %
                    (os.path.join(figures, "fig4t_%s.png" % name), name, seeds, ", ".join(time_plots)),
                    os.path.join(figures, "fig4t_%s.gp" % name))
            for fig, subset in (("fig4", None), ("fig5", ("me_scs", "contact_me_scs", "approach_me_scs",
                                                          "antipodal_me_scs"))):
                chosen = [p for p, k in zip(plots, keys) if subset is None or k[2] in subset]
                if not chosen:
                    continue
                gnuplot("set terminal pngcairo size 1000,650\nset output '%s'\nset title '%s: cvg(G) vs valid "
                        "evaluations (mean, sd over %d seeds)' noenhanced\nset xlabel 'valid evaluations'\n"
                        "set ylabel 'cvg(G)'\nset key outside right noenhanced\nset grid\nplot %s\n" %
                        (os.path.join(figures, "%s_%s.png" % (fig, name)), name, seeds, ", ".join(chosen)),
                        os.path.join(figures, "%s_%s.gp" % (fig, name)))
    # Fig. 6 per hand (objects pooled): the share of successful grasps per 5-degree bin of nu.
    for hand in hands:
        per_method = {m: [v for (h, _, mm), vs in nus.items() if h == hand and mm == m for v in vs] for m in NU_METHODS}
        per_method = {m: v for m, v in per_method.items() if v}
        if not per_method:
            continue
        name = hand.replace(":", "_")
        nu_dat = os.path.join(figures, "fig6_nu_%s.dat" % name)
        with open(nu_dat, "w") as f:
            for method, values in per_method.items():
                for v in values:
                    f.write("%s %.6f %.8f\n" % (method, math.degrees(v), 1.0 / len(values)))
        plots = ["'%s' using (strcol(1) eq '%s' ? bin($2) : NaN):3 smooth freq with boxes title '%s (%d)'" %
                 (nu_dat, m, m, len(v)) for m, v in per_method.items()]
        gnuplot("set terminal pngcairo size 900,550\nset output '%s'\nset title '%s: nu of successful grasps' "
                "noenhanced\nset xlabel 'nu (degrees)'\nset ylabel 'share of successful grasps'\nset key noenhanced\n"
                "set style fill transparent solid 0.4\nset boxwidth 5\nbin(x) = 5 * floor(x / 5) + 2.5\nset xrange [0:180]\n"
                "set arrow from 45, graph 0 to 45, graph 1 nohead dashtype 2\nplot %s\n" %
                (os.path.join(figures, "fig6_nu_%s.png" % name), name, ", ".join(plots)),
                os.path.join(figures, "fig6_nu_%s.gp" % name))

    # 4. results.md with the findings checked.
    def cvg(hand, obj, method, key="cvg_mean"):
        for row in table:
            if (row["hand"], row["object"], row["method"]) == (hand, obj, method):
                return row[key]
        return None

    findings = []
    for hand in hands:
        for suffix, loop in (("", "fresh genomes"), (SEED_LOOP, "the seed's loop")):
            for key, yardstick in (("cvg_mean", "S_G"), ("pooled_mean", "pooled S_G")):
                ahead = [(obj, r + suffix) for obj in objects for r in RANDOM_SCHEMES
                         if cvg(hand, obj, r + suffix) is not None and cvg(hand, obj, "contact_me_scs") is not None]
                if not ahead:
                    continue
                wins = sum(1 for obj, r in ahead if cvg(hand, obj, "contact_me_scs", key) > cvg(hand, obj, r, key))
                findings.append("contact_me_scs ahead of the random schemes (%s) on %s, against %s: %d of %d "
                                "comparisons" % (loop, hand, yardstick, wins, len(ahead)))
        pairs = [(cvg(hand, o, "contact_me_scs"), cvg(hand, o, "me_scs")) for o in objects
                 if cvg(hand, o, "me_scs") is not None and cvg(hand, o, "contact_me_scs") is not None]
        if pairs:
            findings.append("contact prior vs raw me_scs on %s: %s" % (hand, ", ".join(
                "%.3f vs %.3f" % p for p in pairs)))
    for (hand, obj, method), curve in curves.items():
        if method == "antipodal_me_scs" and len(curve) > 2:
            half = curve[len(curve) // 2][1]
            findings.append("antipodal_me_scs on %s / %s: cvg %.3f at half budget, %.3f at the end" %
                            (hand, obj, half, curve[-1][1]))
    for (hand, obj, method), values in nus.items():
        if values:
            inside = sum(1 for v in values if v <= math.pi / 4) / len(values)
            findings.append("%s on %s / %s: %.0f%% of %d successful grasps have nu in [0, pi/4]" %
                            (method, hand, obj, 100 * inside, len(values)))
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    lines = ["# Results of the paper suite (`benchmarks/paper/paper_suite.py %s`)" % " ".join(sys.argv[1:]),
             "", "Machine: %s, %d cores; the runs took %.0f s (sum of their wall times, reference runs included; "
                 "start-up, files and plots come on top); this invocation of the suite took %.0f s." % (
                     cpu, os.cpu_count() or 1, run_seconds[0], time.time() - started),
             "", "cvg(G) at one count of valid evaluations for every method of a hand and object (the "
             "smallest count at which a run ended; between generations read linearly), against S_G and "
             "against the pooled S_G (S_G united with every success of every run of that hand and object) and "
             "against the seed's own published S_G (../shared/reference_sets, COM frame); "
             "mean +- sd over seeds. s per run and evals/s (all evaluations, overlaps included) are for the "
             "whole run.", "",
             "| hand | object | method | cvg(G) | vs pooled S_G (size) | vs the seed's S_G (size) | at valid evals | "
             "s per run | evals/s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in table:
        seed_cell = ("%.3f +- %.3f (%d)" % (row["seed_mean"], row["seed_sd"], row["seed_size"])
                     if "seed_mean" in row else "-")
        lines.append("| %s | %s | %s | %.3f +- %.3f | %.3f +- %.3f (%d) | %s | %d | %.0f | %.0f |" % (
            row["hand"], row["object"], row["method"], row["cvg_mean"], row["cvg_sd"], row["pooled_mean"],
            row["pooled_sd"], row["pooled_size"], seed_cell, row["at"], row["wall"], row["evals_per_s"]))
    lines += ["", "What the evaluations bought (means over seeds): successes per valid evaluation, distinct "
              "successful 1 cm positions per 1,000 valid evaluations, and the share of the grasps that "
              "reached the object that repeat an earlier genome.", "",
              "| hand | object | method | successes / eval | positions / 1k evals | duplicates |",
              "|---|---|---|---|---|---|"]
    for row in table:
        lines.append("| %s | %s | %s | %.2f | %.0f | %.0f%% |" % (row["hand"], row["object"], row["method"],
                                                             row["success_rate"], row["positions_per_k"],
                                                             100 * row["duplicates"]))
    timed = [row for row in table if "time_to" in row]
    if timed:
        lines += ["", "Time to coverage of the seed's S_G: wall seconds until a run's successes cover each "
                  "share of the seed's published reference set (mean over the seeds that reach it; reached / "
                  "seeds in brackets).", "",
                  "| hand | object | method | " + " | ".join("cvg %.2f" % l for l in TIME_LEVELS) + " |",
                  "|---|---|---|" + "---|" * len(TIME_LEVELS)]
        for row in timed:
            cells = []
            for level in TIME_LEVELS:
                reached = [t for t in row["time_to"][level] if t is not None]
                cells.append("%.0f s (%d/%d)" % (statistics.mean(reached), len(reached), len(row["time_to"][level]))
                             if reached else "- (0/%d)" % len(row["time_to"][level]))
            lines.append("| %s | %s | %s | %s |" % (row["hand"], row["object"], row["method"], " | ".join(cells)))
    lines += ["", "## The paper's findings, checked", ""] + ["- " + f for f in findings]
    lines += ["", "Figures: %s (fig4_* per hand and object, fig4t_* the same against wall time, fig5_* prior comparison, fig6_nu_<hand>.png, "
              "fig7 heat maps in each object folder)." % figures]
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    if args.results:
        publish(args.results, lines, figures, args.out, hands, objects)
    print("results: %s" % os.path.join(args.out, "results.md"))


# Everything from this line on in a published results page is hand-written analysis, kept when
# the suite publishes new numbers above it.
ANALYSIS_MARKER = "<!-- analysis: kept by paper_suite.py --results -->"


def publish(page, lines, figures, out, hands, objects):
    """Writes `page` (e.g. docs/results.md): the generated tables and findings, the figures copied
    to results/ beside it and embedded, then the page's hand-written analysis if it had one."""
    kept = ""
    if os.path.isfile(page):
        with open(page) as f:
            text = f.read()
        if ANALYSIS_MARKER in text:
            kept = text[text.index(ANALYSIS_MARKER):]
    image_dir = os.path.join(os.path.dirname(os.path.abspath(page)), "results")
    os.makedirs(image_dir, exist_ok=True)
    images = []
    for hand in hands:
        h = hand.replace(":", "_")
        for obj in objects:
            o = obj.replace(":", "_")
            for fig, what in (("fig4", "every method"), ("fig5", "prior comparison (ME_scs)")):
                images.append((os.path.join(figures, "%s_%s_%s.png" % (fig, h, o)), "%s / %s, %s" % (hand, obj, what)))
            for method in ("contact_me_scs", "contact_rand"):
                images.append((os.path.join(out, h, o, "fig7_heatmap_%s.png" % method),
                               "%s / %s, successful positions of %s (seed 0)" % (hand, obj, method),
                               "fig7_%s_%s_%s.png" % (h, o, method)))
        images.append((os.path.join(figures, "fig6_nu_%s.png" % h), "%s, nu of successful grasps" % hand))
    body = list(lines[:-1])  # the last line points at the run folder's figures
    body += ["", "## Figures", ""]
    for path, title, *rename in images:
        if os.path.isfile(path):
            name = rename[0] if rename else os.path.basename(path)
            shutil.copy(path, os.path.join(image_dir, name))
            body += ["![%s](results/%s)" % (title, name), ""]
    with open(page, "w") as f:
        f.write("\n".join(body) + "\n" + (("\n" + kept) if kept else ""))


if __name__ == "__main__":
    main()
