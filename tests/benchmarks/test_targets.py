"""benchmarks/search/targets.py on run folders made by hand: the ratios it prints are the ones the
curves give, a target missed is reported missed, and a budget not reached is never counted as met.

  python3 tests/benchmarks/test_targets.py
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "benchmarks", "search", "targets.py")
sys.path.insert(0, os.path.dirname(SCRIPT))
import targets  # noqa: E402

N_REFERENCE = 400  # S_G: positions (i cm, 0, 0), the even ones robust


def write_reference(root):
    os.makedirs(os.path.join(root, "ref", "panda_2f"))
    with open(os.path.join(root, "ref", "panda_2f", "banana.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y", "z", "fitness"])
        for i in range(N_REFERENCE):
            w.writerow([i / 100.0, 0.0, 0.0, 2 if i % 2 == 0 else 1])


def write_run(root, name, method, generations, seed=0):
    """generations: [(valid evaluations at the end, cpu s, [(reference index, fitness), ...])]."""
    d = os.path.join(root, name)
    os.makedirs(d)
    with open(os.path.join(d, "config.yaml"), "w") as f:
        f.write("qdgrasp_version: 0.1.0\nhand: panda_2f\nobject: banana\nmethod: %s\nseed: %d\nassets: %s\n"
                % (method, seed, os.path.join(root, "assets")))
    with open(os.path.join(d, "stats.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["generation", "evaluations", "wall_seconds", "cpu_seconds", "coverage"])
        for g, (evaluations, cpu, _) in enumerate(generations):
            w.writerow([g, evaluations, cpu, cpu, ""])
    with open(os.path.join(d, "grasps.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "generation", "success", "fitness", "com_x", "com_y", "com_z"])
        n = 0
        for g, (_, _, successes) in enumerate(generations):
            for index, fitness in successes:
                w.writerow([n, g, 1, fitness, index / 100.0, 0.0, 0.0])
                n += 1
            w.writerow([n, g, 0, 0, 5.0, 5.0, 5.0])  # a failure: never counted
            n += 1
    return d


def linear_run(per_generation, generation_size, budget, fitness, start=0, cpu_per_evaluation=1.0):
    """A run covering `per_generation` new reference positions per generation, from `start`."""
    out, index = [], start
    for g in range(1, budget // generation_size + 1):
        out.append((g * generation_size, g * generation_size * cpu_per_evaluation,
                    [(i % N_REFERENCE, fitness(i)) for i in range(index, index + per_generation)]))
        index += per_generation
    return out


def run_script(root, *runs):
    p = subprocess.run([sys.executable, SCRIPT, "--references", os.path.join(root, "ref")] + list(runs),
                       capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


class Targets(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name
        write_reference(self.root)

    def tearDown(self):
        self.tmp.cleanup()

    def test_ratios_and_verdicts(self):
        # Paper: 4 positions per 500 evaluations (every one robust), to 20,000: 160 of 400.
        paper = write_run(self.root, "paper", "antipodal_rand",
                          linear_run(4, 500, 20000, lambda i: 2))
        # Explore: 6 positions per 500 (1.5x everywhere, robust coverage too), at half the CPU.
        explore = write_run(self.root, "explore", "mixture_explore",
                            linear_run(6, 500, 20000, lambda i: 2, start=0, cpu_per_evaluation=0.5))
        keys, robust_keys = targets.read_reference(os.path.join(self.root, "ref", "panda_2f", "banana.csv"))
        curve_p = targets.read_curves(paper, keys, robust_keys)
        curve_e = targets.read_curves(explore, keys, robust_keys)
        self.assertAlmostEqual(targets.at(curve_p, 2000, 1), 16 / 400)
        self.assertAlmostEqual(targets.at(curve_e, 2000, 1), 24 / 400)
        self.assertAlmostEqual(targets.at(curve_p, 750, 1), 6 / 400)  # halfway between 500 and 1,000
        self.assertIsNone(targets.at(curve_p, 20500, 1))
        # Robust positions: the even reference indices.
        self.assertAlmostEqual(targets.at(curve_p, 2000, 2), 8 / 200)
        [row] = targets.check_group({"explore": curve_e}, {"paper": curve_p})
        for b in targets.HEADLINE:
            self.assertAlmostEqual(row["cvg"][b], 1.5)
        self.assertAlmostEqual(row["min"][0], 1.5)
        # The paper run's 20,000 coverage (0.4) after 20,000 CPU-s; explore reaches it at 13,500
        # evaluations (6 x 27 = 162 >= 160), 6,750 CPU-s.
        cpu, _, name, level = row["time"]
        self.assertEqual(name, "paper")
        self.assertAlmostEqual(level, 0.4)
        self.assertAlmostEqual(cpu, 20000 / 6750)
        rc, out, err = run_script(self.root, paper, explore)
        self.assertEqual(rc, 0, err)
        self.assertIn("1.3x at 2k / 5k / 20k: explore met", out)
        self.assertIn("never below from 500: explore met", out)
        self.assertIn("2x sooner: explore met", out)
        self.assertIn("robust gain >= cvg gain: explore met", out)
        # Ceiling: at 2,000 evaluations every one a new S_G position covers 2000 / 400 -> all of S_G
        # (1.0) against the paper run's 0.04: 25x; at 500, 500 / 400 -> 1.0 against 0.01: 100x.
        self.assertIn("| panda_2f | banana | 0 | 400 | 100.00x / 25.00x / 10.00x / 2.50x |", out)
        self.assertAlmostEqual(targets.ceiling(len(keys), {"paper": curve_p}, 20000), 2.5)

    def test_missed_targets_are_reported(self):
        paper = write_run(self.root, "paper", "contact_rand", linear_run(4, 500, 20000, lambda i: 2))
        # Below the paper run for its first generation, 1.2x after; robust only every other success.
        gens = [(500, 500.0, [(i, 1) for i in range(3)])]
        index = 3
        for g in range(2, 41):
            n = 5 if g % 5 else 4
            gens.append((g * 500, g * 500.0, [(i, 2 if i % 4 == 0 else 1) for i in range(index, index + n)]))
            index += n
        explore = write_run(self.root, "explore", "contact_explore", gens)
        rc, out, err = run_script(self.root, paper, explore)
        self.assertEqual(rc, 0, err)
        self.assertIn("1.3x at 2k / 5k / 20k: explore NOT met", out)
        self.assertIn("never below from 500: explore NOT met", out)
        self.assertIn("0.75x (500)", out)
        self.assertIn("robust gain >= cvg gain: explore NOT met", out)
        self.assertIn("2x sooner: explore NOT met", out)

    def test_budgets_not_reached_are_not_measured(self):
        paper = write_run(self.root, "paper", "approach_rand", linear_run(4, 500, 5000, lambda i: 2))
        explore = write_run(self.root, "explore", "approach_explore", linear_run(8, 500, 20000, lambda i: 2))
        rc, out, err = run_script(self.root, paper, explore)
        self.assertEqual(rc, 0, err)
        # 2,000 and 5,000 met, 20,000 not reached by the paper run: the 1.3x target counts those two.
        self.assertIn("1.3x at 2k / 5k / 20k: explore met", out)
        self.assertIn("2x sooner: explore not measured", out)
        self.assertIn("2.00x / 2.00x / 2.00x / 2.00x / - / -", out)
        # A group without a paper run is said so, not passed.
        other = write_run(self.root, "explore_seed1", "approach_explore", linear_run(8, 500, 2000, lambda i: 2), seed=1)
        rc, out, err = run_script(self.root, paper, explore, other)
        self.assertIn("(no paper run to compare with)", out)
        # An explore run stopped at 2,000, short of the paper run's 20,000 coverage: its time target
        # is not measured (it might get there sooner, or never), not a 0x miss.
        full = write_run(self.root, "paper_full", "approach_rand", linear_run(4, 500, 20000, lambda i: 2), seed=2)
        short = write_run(self.root, "explore_short", "approach_explore", linear_run(8, 500, 2000, lambda i: 2), seed=2)
        rc, out, err = run_script(self.root, full, short)
        self.assertEqual(rc, 0, err)
        self.assertIn("2x sooner: explore_short not measured", out)
        self.assertIn("- (stopped before paper_full's 0.400)", out)

    def test_means_over_seeds(self):
        # Seeds 0 and 1 of antipodal_rand (4 positions per 500 each) and of mixture_explore (6 and
        # 2 per 500: 1.5x and 0.5x per seed, 1.0x in the mean); contact_rand (10 per 500) only on
        # seed 0, so it is left out of the means (it has no seed 1 to average over) but is the
        # best paper run of seed 0's group.
        runs = [write_run(self.root, "ar0", "antipodal_rand", linear_run(4, 500, 20000, lambda i: 2), seed=0),
                write_run(self.root, "ar1", "antipodal_rand", linear_run(4, 500, 20000, lambda i: 2), seed=1),
                write_run(self.root, "cr0", "contact_rand", linear_run(10, 500, 20000, lambda i: 2), seed=0),
                write_run(self.root, "me0", "mixture_explore", linear_run(6, 500, 20000, lambda i: 2), seed=0),
                write_run(self.root, "me1", "mixture_explore", linear_run(2, 500, 20000, lambda i: 2), seed=1)]
        rc, out, err = run_script(self.root, *runs)
        self.assertEqual(rc, 0, err)
        self.assertIn("| panda_2f | banana | 0 | me0 | ar0, cr0 | 0.60x / 0.60x / 0.60x / 0.60x / 0.60x / 0.60x |", out)
        self.assertIn("| panda_2f | banana | 1 | me1 | ar1 | 0.50x / 0.50x / 0.50x / 0.50x / 0.50x / 0.50x |", out)
        self.assertIn("| panda_2f | banana | mixture_explore | 0, 1 | antipodal_rand | "
                      "1.00x / 1.00x / 1.00x / 1.00x / 1.00x / 1.00x | 1.00x / 1.00x / 1.00x |", out)
        # One seed only: no mean is printed.
        rc, out, err = run_script(self.root, runs[0], runs[3])
        self.assertNotIn("Over seeds", out)

    def test_curve_files_stand_for_their_runs(self):
        # --save-curves writes each run's curve; read back, the curves print the same tables.
        paper = write_run(self.root, "paper", "antipodal_rand", linear_run(4, 500, 20000, lambda i: 2))
        explore = write_run(self.root, "explore", "mixture_explore",
                            linear_run(6, 500, 20000, lambda i: 2 if i % 3 else 1, cpu_per_evaluation=0.5))
        saved = os.path.join(self.root, "curves")
        rc, out, err = run_script(self.root, paper, explore, "--save-curves", saved)
        self.assertEqual(rc, 0, err)
        self.assertEqual(sorted(os.listdir(saved)), ["explore.csv", "paper.csv"])
        files = [os.path.join(saved, n) for n in ("paper.csv", "explore.csv")]
        with open(files[0]) as f:
            text = f.read()
        self.assertIn("# config: assets: <path>/assets\n", text)  # no machine path kept
        self.assertNotIn(self.root, text)
        rc, again, err = run_script(self.root, *files)
        self.assertEqual(rc, 0, err)
        self.assertEqual(again, out)
        self.assertIn("| panda_2f | banana | 0 | explore | paper | 1.50x / 1.50x / 1.50x / 1.50x / 1.50x / 1.50x |", again)
        # A curve and a run folder of the same name in one group: refused, not silently merged.
        rc, _, err = run_script(self.root, paper, files[0])
        self.assertNotEqual(rc, 0)
        self.assertIn("a second run named paper", err)
        # Measured against another S_G, or a row cut short: refused, naming the file.
        with open(files[0]) as f:
            text = f.read()
        other = os.path.join(self.root, "other.csv")
        with open(other, "w") as f:
            f.write(text.replace("# reference_positions: 400", "# reference_positions: 399"))
        rc, _, err = run_script(self.root, other, files[1])
        self.assertNotEqual(rc, 0)
        self.assertIn("other.csv: measured against an S_G of 399 positions, --references has 400", err)
        with open(other, "w") as f:
            f.write(text + "20500,0.5\n")
        rc, _, err = run_script(self.root, other, files[1])
        self.assertNotEqual(rc, 0)
        self.assertIn("other.csv:%d: 2 fields, a curve row has 5" % (text.count("\n") + 1), err)

    def test_bad_input_names_the_folder(self):
        rc, _, err = run_script(self.root, os.path.join(self.root, "nothing"))
        self.assertNotEqual(rc, 0)
        self.assertIn("nothing: not a run folder (no config.yaml)", err)
        d = write_run(self.root, "odd", "my_method", linear_run(1, 500, 500, lambda i: 1))
        rc, _, err = run_script(self.root, d)
        self.assertNotEqual(rc, 0)
        self.assertIn("odd/config.yaml: method 'my_method'", err)


if __name__ == "__main__":
    unittest.main()
