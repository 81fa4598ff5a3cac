#!/usr/bin/env python3
"""Issue 14's targets, checked on run folders: does each explore run beat the best of the paper's
methods run beside it (same hand, object and seed)?

Every run folder (`qdgrasp run ... --out DIR`) is placed by its config.yaml (hand, object,
method, seed); runs of the paper's methods (benchmarks/paper/paper_suite.py METHODS, fresh random
baselines) are the yardstick, runs of qdgrasp's explore methods are checked against them. Coverage
is the seed's measure of the seed's S_G (`--references DIR/<hand>/<object>.csv`, COM frame, 1 cm
rounded positions, set semantics); robust coverage the same over fitness-2 successes and the
fitness-2 part of S_G. Curves are read between generation ends linearly from (0, 0), as the paper
suite's tables are (`paper_suite.interpolate`), so that runs with other batch sizes compare at one
count of valid evaluations.

For each explore run, against the best paper run at each budget (not one paper method for all):

  ratio B      cvg(explore) / max over paper runs of cvg at B valid evaluations (target >= 1.3 at
               2,000, 5,000 and 20,000);
  min ratio    the smallest such ratio on the grid 500, 1,000, ..., 20,000, as far as the explore
               run and every paper run reached (target >= 1: never below from 500);
  robust B     the same ratio for robust coverage (target: >= the coverage ratio at 2,000, 5,000
               and 20,000);
  sooner       the paper run with the best coverage at 20,000: its CPU seconds to its first
               generation end at or past 20,000, over the explore run's CPU seconds to its first
               generation end at that coverage (target >= 2). CPU seconds rather than wall
               seconds because runs here share cores with others (one thread per run); the wall
               ratio is printed beside it. An explore run that stopped before 20,000 without
               reaching that coverage is "not measured", one that ran 20,000 and did not "0.00x".

A third table, for each hand, object and explore method run with two or more seeds, gives the same
coverage and robust ratios between means over the seeds (each paper method averaged over the same
seeds, the best mean taken), as papers report a method over seeds; the verdicts are the per-seed
table's, the stricter reading.

A budget some run of the group did not reach is left out ("-"), and a target whose budgets are all
missing is "not measured", never a pass. A second table gives each group's ceiling: the ratio a
search would reach if every valid evaluation were a success at a new position of S_G
(min(1, B / |S_G|) over the best paper run's cvg), which says where a target is out of reach of
any search that counts its budget in valid evaluations.

  python3 benchmarks/search/targets.py --references ../shared/reference_sets runs/*/

A run may also be given as a curve file (`--save-curves DIR` writes one per run folder read:
DIR/<folder name>.csv), so that a measurement outlives the run folder it came from (grasps.csv of
a 20,000-evaluation run is tens of MB; its curve, a few kB): `#` lines carry the run's hand,
object, method, seed, the size of the S_G it was measured against (checked against --references
when read back) and its config.yaml; then one row per generation end, valid evaluations, cvg,
robust cvg, CPU and wall seconds. benchmarks/search/curves/ holds those of the runs in
docs/results.md since session 32.

Only the standard library.
"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper"))
from paper_suite import METHODS, interpolate  # noqa: E402
import compare_runs  # noqa: E402  (beside this script)

HEADLINE = (500, 1000, 2000, 5000, 10000, 20000)
RATIO_BUDGETS = (2000, 5000, 20000)  # the budgets of the 1.3x and robust targets
GRID_STEP = 500  # "never below ... from 500": the curves are compared every 500 valid evaluations
TIME_BUDGET = 20000


CURVE_COLUMNS = ("valid_evaluations", "cvg", "robust_cvg", "cpu_seconds", "wall_seconds")


def is_curve_file(run):
    return os.path.isfile(run) and run.endswith(".csv")


def config_of(lines, where):
    """hand, object, method, seed from config.yaml's top-level lines (no YAML library needed:
    qdgrasp writes them as `key: value`)."""
    out = {}
    for line in lines:
        m = re.match(r"^(hand|object|method|seed): *(.*)$", line.rstrip("\n"))
        if m:
            out[m.group(1)] = m.group(2).strip().strip('"')
    missing = [k for k in ("hand", "object", "method", "seed") if k not in out]
    if missing:
        raise SystemExit("%s: no top-level %s" % (where, ", ".join(missing)))
    return out


def config_lines(run):
    """config.yaml's lines, of a run folder or as kept in a curve file's `# config: ` lines."""
    if is_curve_file(run):
        with open(run) as f:
            return [line[len("# config: "):] for line in f if line.startswith("# config: ")]
    path = os.path.join(run, "config.yaml")
    if not os.path.isfile(path):
        raise SystemExit("%s: not a run folder (no config.yaml) nor a curve file (*.csv)" % run)
    with open(path) as f:
        return f.readlines()


def read_config(run):
    return config_of(config_lines(run), run if is_curve_file(run) else os.path.join(run, "config.yaml"))


def run_name(run):
    name = os.path.basename(os.path.normpath(run))
    return name[:-len(".csv")] if is_curve_file(run) else name


def save_curve(path, run, curve, reference_size):
    with open(path, "w") as f:
        f.write("# a run's coverage curve (benchmarks/search/targets.py --save-curves), from %s\n" % run_name(run))
        f.write("# reference_positions: %d\n" % reference_size)
        for line in config_lines(run):
            # A machine's absolute paths (assets: /home/...) say nothing on another machine: kept
            # as their last component only.
            line = re.sub(r"^(\s*[\w.]+: *)(/\S*)$", lambda m: m.group(1) + "<path>/" + os.path.basename(m.group(2)),
                          line.rstrip("\n"))
            f.write("# config: " + line + "\n")
        f.write(",".join(CURVE_COLUMNS) + "\n")
        for row in curve:
            f.write("%d,%.6f,%.6f,%.3f,%.3f\n" % row)


def read_curve_file(path, reference_size):
    """A curve file's rows; refused when it was measured against another S_G than --references'."""
    rows, size = [], None
    with open(path) as f:
        for number, line in enumerate(f, 1):
            if line.startswith("# reference_positions: "):
                size = int(line.split(":")[1])
            elif line.startswith("#") or line.startswith(CURVE_COLUMNS[0]) or not line.strip():
                continue
            else:
                fields = line.strip().split(",")
                if len(fields) != len(CURVE_COLUMNS):
                    raise SystemExit("%s:%d: %d fields, a curve row has %d (%s)"
                                     % (path, number, len(fields), len(CURVE_COLUMNS), ",".join(CURVE_COLUMNS)))
                try:
                    rows.append((int(fields[0]),) + tuple(float(v) for v in fields[1:]))
                except ValueError:
                    raise SystemExit("%s:%d: not a number in %r" % (path, number, line.strip()))
    if size != reference_size:
        raise SystemExit("%s: measured against an S_G of %s positions, --references has %d"
                         % (path, size, reference_size))
    return rows


def read_reference(path):
    """(rounded positions of S_G, those of its robust part)."""
    keys, robust, _ = compare_runs.read_reference(path)
    return keys, robust


def read_curves(run_dir, keys, robust_keys):
    """[(valid evaluations, cvg, robust cvg, cpu s, wall s)] at every generation end, from
    compare_runs' readers of grasps.csv and stats.csv (or a curve file's rows)."""
    if is_curve_file(run_dir):
        return read_curve_file(run_dir, len(keys))
    by_generation = {}
    for generation, _, k, robust in compare_runs.read_successes(run_dir):
        cells, robust_cells = by_generation.setdefault(generation, (set(), set()))
        cells.add(k)
        if robust:
            robust_cells.add(k)
    found, found_robust, out = set(), set(), []
    for evaluations, wall, cpu, _, generation in compare_runs.read_stats(run_dir):
        cells, robust_cells = by_generation.get(generation, (set(), set()))
        found |= cells & keys
        found_robust |= robust_cells & robust_keys
        out.append((evaluations, len(found) / len(keys), len(found_robust) / max(len(robust_keys), 1), cpu, wall))
    return out


def at(curve, budget, column):
    """A curve's `column` (1: cvg, 2: robust cvg) at `budget` valid evaluations, None past its end."""
    if not curve or curve[-1][0] < budget:
        return None
    return interpolate([(row[0], row[column]) for row in curve], budget)


def ratio(a, b):
    if a is None or b is None:
        return None
    return a / b if b > 0 else (float("inf") if a > 0 else 1.0)


def best_paper(paper, budget, column):
    """(value, run name) of the best paper run at `budget`, None if a paper run did not reach it:
    a paper method that stopped early must not make the yardstick look lower than it is."""
    values = [(at(curve, budget, column), name) for name, curve in paper.items()]
    if not values or any(v is None for v, _ in values):
        return None
    return max(values)


def time_sooner(explore_curve, paper):
    """(cpu ratio, wall ratio, paper run name, level) for the paper run best at TIME_BUDGET."""
    best = best_paper(paper, TIME_BUDGET, 1)
    if best is None:
        return None
    _, name = best
    goal = next(row for row in paper[name] if row[0] >= TIME_BUDGET)
    hit = next((row for row in explore_curve if row[1] >= goal[1]), None)
    if hit is None:
        # Never reached: a miss if the explore run went the whole budget, unknown if it stopped
        # before (a short experiment), never a 0x that reads as a miss.
        if explore_curve[-1][0] < TIME_BUDGET:
            return (None, None, name, goal[1])
        return (0.0, 0.0, name, goal[1])
    return (goal[3] / hit[3], goal[4] / hit[4], name, goal[1])


def fmt(x, spec="%.2fx"):
    return "-" if x is None else spec % x


def verdict(values, test):
    values = [v for v in values if v is not None]
    if not values:
        return "not measured"
    return "met" if all(test(v) for v in values) else "NOT met"


def check_group(explore, paper):
    """One row per explore run: its ratios against the best paper run of its group."""
    rows = []
    paper_end = min(curve[-1][0] for curve in paper.values())
    for name, curve in sorted(explore.items()):
        grid = list(range(GRID_STEP, min(curve[-1][0], paper_end, TIME_BUDGET) + 1, GRID_STEP))
        cvg = {b: ratio(at(curve, b, 1), (best_paper(paper, b, 1) or (None,))[0]) for b in HEADLINE}
        rob = {b: ratio(at(curve, b, 2), (best_paper(paper, b, 2) or (None,))[0]) for b in RATIO_BUDGETS}
        along = [ratio(at(curve, b, 1), (best_paper(paper, b, 1) or (None,))[0]) for b in grid]
        along = [r for r in along if r is not None]
        low = min(zip(along, grid)) if along else None
        rows.append({"run": name, "cvg": cvg, "robust": rob, "min": low, "time": time_sooner(curve, paper)})
    return rows


def ceiling(reference_size, paper, budget):
    """The largest ratio any search can reach at `budget` over the best paper run: every valid
    evaluation a success at a new position of S_G covers min(|S_G|, budget) of its positions."""
    best = best_paper(paper, budget, 1)
    if best is None or best[0] <= 0:
        return None
    return min(1.0, budget / reference_size) / best[0]


def seed_means(pairs):
    """One row per (hand, object, explore method) run with 2 or more seeds: the mean over its seeds
    of its cvg (robust cvg) at each budget over the best of the paper methods' means over the same
    seeds, as papers report a method over seeds. A paper method lacking one of those seeds is left
    out; a budget some averaged run did not reach is None. `pairs` maps (hand, object) to
    {(kind, method): {seed: curve}}."""
    def mean_at(by_seed, seeds, budget, column):
        values = [at(by_seed[s], budget, column) for s in seeds]
        return None if any(v is None for v in values) else sum(values) / len(values)

    rows = []
    for (hand, obj), curves in sorted(pairs.items()):
        for (kind, method), by_seed in sorted(curves.items()):
            seeds = sorted(by_seed)
            if kind != "explore" or len(seeds) < 2:
                continue
            papers = sorted(m for (k, m), runs in curves.items() if k == "paper" and set(seeds) <= set(runs))
            ratios = []
            for column, budgets in ((1, HEADLINE), (2, RATIO_BUDGETS)):
                out = {}
                for b in budgets:
                    paper = [mean_at(curves[("paper", m)], seeds, b, column) for m in papers]
                    out[b] = None if not paper or None in paper else ratio(mean_at(by_seed, seeds, b, column), max(paper))
                ratios.append(out)
            rows.append((hand, obj, method, seeds, papers) + tuple(ratios))
    return rows


def budget_labels(budgets):
    return " / ".join("%dk" % (b // 1000) if b >= 1000 else str(b) for b in budgets)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="run folders or curve files (paper methods and explore methods)")
    ap.add_argument("--references", required=True, help="folder of S_G CSVs: <hand>/<object>.csv")
    ap.add_argument("--save-curves", metavar="DIR", help="write each run folder's curve to DIR/<folder name>.csv")
    args = ap.parse_args()
    if args.save_curves:
        os.makedirs(args.save_curves, exist_ok=True)

    groups, methods, pairs = {}, {}, {}
    for run in args.runs:
        config = read_config(run)
        methods[run] = config["method"]
        if config["method"] not in METHODS:
            raise SystemExit("%s: method %r is not one of the paper suite's"
                             % (run if is_curve_file(run) else os.path.join(run, "config.yaml"), config["method"]))
        key = (config["hand"], config["object"], config["seed"])
        kind = "explore" if config["method"].endswith("_explore") else "paper"
        name = run_name(run)
        if name in groups.get(key, {}).get(kind, {}):
            raise SystemExit("%s: a second run named %s for %s" % (run, name, "/".join(key)))
        groups.setdefault(key, {"explore": {}, "paper": {}})[kind][name] = run

    print("| hand | object | seed | explore run | paper runs | cvg ratio at %s | min ratio from 500 (at) | "
          "robust ratio at 2k / 5k / 20k | sooner (CPU, wall; to whose 20k cvg) |"
          % budget_labels(HEADLINE))
    print("|---|---|---|---|---|---|---|---|---|")
    ceilings = []
    verdicts = {"1.3x at 2k / 5k / 20k": [], "never below from 500": [], "robust gain >= cvg gain": [],
                "2x sooner": []}
    for (hand, obj, seed), runs in sorted(groups.items()):
        reference = os.path.join(args.references, hand, obj + ".csv")
        if not os.path.exists(reference):
            raise SystemExit("--references: no S_G for %s / %s (%s)" % (hand, obj, reference))
        keys, robust_keys = read_reference(reference)
        explore = {n: read_curves(d, keys, robust_keys) for n, d in runs["explore"].items()}
        paper = {n: read_curves(d, keys, robust_keys) for n, d in runs["paper"].items()}
        if args.save_curves:
            for kind, named in (("explore", explore), ("paper", paper)):
                for n, curve in named.items():
                    if not is_curve_file(runs[kind][n]):
                        save_curve(os.path.join(args.save_curves, n + ".csv"), runs[kind][n], curve, len(keys))
        if not explore or not paper:
            print("| %s | %s | %s | %s | %s | (no %s run to compare with) | | | |"
                  % (hand, obj, seed, ", ".join(sorted(explore)) or "-", ", ".join(sorted(paper)) or "-",
                     "paper" if not paper else "explore"))
            continue
        for kind, named in (("explore", explore), ("paper", paper)):
            for n, curve in named.items():
                pairs.setdefault((hand, obj), {}).setdefault((kind, methods[runs[kind][n]]), {})[seed] = curve
        rows = check_group(explore, paper)
        ceilings.append((hand, obj, seed, len(keys), [ceiling(len(keys), paper, b) for b in (500,) + RATIO_BUDGETS]))
        for row in rows:
            t = row["time"]
            print("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                hand, obj, seed, row["run"], ", ".join(sorted(runs["paper"])),
                " / ".join(fmt(row["cvg"][b]) for b in HEADLINE),
                "-" if row["min"] is None else "%.2fx (%d)" % row["min"],
                " / ".join(fmt(row["robust"][b]) for b in RATIO_BUDGETS),
                "-" if t is None else
                "- (stopped before %s's %.3f)" % t[2:] if t[0] is None else "%.2fx, %.2fx (%s, %.3f)" % t))
            verdicts["1.3x at 2k / 5k / 20k"].append((row["run"], [row["cvg"][b] for b in RATIO_BUDGETS],
                                                     lambda v: v >= 1.3))
            verdicts["never below from 500"].append((row["run"], [row["min"] and row["min"][0]], lambda v: v >= 1.0))
            verdicts["robust gain >= cvg gain"].append(
                (row["run"], [None if row["robust"][b] is None or row["cvg"][b] is None else
                              row["robust"][b] - row["cvg"][b] for b in RATIO_BUDGETS], lambda v: v >= -1e-12))
            verdicts["2x sooner"].append((row["run"], [t[0] if t else None], lambda v: v >= 2.0))
    print("\nThe ceiling: the ratio over the best paper run that a search would reach if every valid "
          "evaluation were a success at a new position of S_G:")
    print("| hand | object | seed | S_G positions | at 500 / 2k / 5k / 20k |")
    print("|---|---|---|---|---|")
    for hand, obj, seed, size, values in ceilings:
        print("| %s | %s | %s | %d | %s |" % (hand, obj, seed, size, " / ".join(fmt(v) for v in values)))
    means = seed_means(pairs)
    if means:
        print("\nOver seeds: each method's mean cvg over the seeds, the explore method's over the best paper "
              "method's (each paper method averaged over the same seeds):")
        print("| hand | object | explore method | seeds | paper methods | cvg ratio at %s | robust ratio at 2k / 5k / 20k |"
              % budget_labels(HEADLINE))
        print("|---|---|---|---|---|---|---|")
        for hand, obj, method, seeds, papers, cvg, rob in means:
            print("| %s | %s | %s | %s | %s | %s | %s |" % (
                hand, obj, method, ", ".join(seeds), ", ".join(papers),
                " / ".join(fmt(cvg[b]) for b in HEADLINE), " / ".join(fmt(rob[b]) for b in RATIO_BUDGETS)))
    print("\nTargets, per explore run (a budget no run of the group reached is not counted):")
    for target, entries in verdicts.items():
        print("- %s: %s" % (target, "; ".join("%s %s" % (run, verdict(values, test)) for run, values, test in entries)
                            or "no explore run with paper runs beside it"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
