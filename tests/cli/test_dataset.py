"""`qdgrasp dataset` in local processes: two processes on one folder at once, a process killed with
SIGKILL mid-job and resumed, a broken object among good ones, a folder holding another plan.
Every job's files must equal those of a dataset made by one process with other thread counts.

usage: test_dataset.py QDGRASP WORKDIR"""
import csv
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_compare import compare_h5, compare_runs  # noqa: E402

qdgrasp, work = sys.argv[1], os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
# Two priors with genomes of different widths (contact 7 genes, antipodal 4): the merged files pad.
PLAN = ["--objects", "builtin:box", "builtin:can", "--hands", "builtin:parallel", "--methods", "contact_me_scs", "antipodal_rand",
        "--seeds", "0", "--budget", "100", "--batch", "50"]
failures = []


def run(args, **kw):
    return subprocess.run([qdgrasp, "dataset"] + args, capture_output=True, text=True, **kw)


def index(folder):
    with open(os.path.join(folder, "index.csv"), newline="") as f:
        return list(csv.DictReader(f))


def compare(a, b, what):
    problems = []
    jobs = [r["name"] for r in index(a)]
    for job in jobs:
        problems += compare_runs(os.path.join(a, "runs", job), os.path.join(b, "runs", job))
    for name in sorted(os.listdir(os.path.join(a, "grasps"))):
        problems += compare_h5(os.path.join(a, "grasps", name), os.path.join(b, "grasps", name))
    if any(r["status"] != "done" for r in index(b)):
        problems.append(f"{b}: not every job done: {[(r['name'], r['status']) for r in index(b)]}")
    print(f"{what}: {len(jobs)} jobs {'identical' if not problems else 'DIFFERENT'}")
    failures.extend(f"{what}: {p}" for p in problems)


one = os.path.join(work, "one")
r = run(["--out", one, "--threads", "2"] + PLAN)
if r.returncode != 0 or len(os.listdir(os.path.join(one, "grasps"))) != 2:
    failures.append(f"one-process dataset: exit {r.returncode}\n{r.stdout}{r.stderr}")

# The merged view: every grasp of every run, in job order, each /grasps dataset equal to its run's
# (narrower genomes padded with NaN), /sources naming the runs.
for name in sorted(os.listdir(os.path.join(one, "grasps"))):
    with h5py.File(os.path.join(one, "grasps", name), "r") as m:
        sources = [x.decode() for x in m["sources"][()]]
        source = m["grasps/qd/source"][()]
        for k, run_name in enumerate(sources):
            with h5py.File(os.path.join(one, "runs", run_name, "grasps.h5"), "r") as r1:
                def check(path, obj):
                    if not isinstance(obj, h5py.Dataset) or path == "joint_names":
                        return
                    mine, merged = obj[()], m["grasps/" + path][()][source == k]
                    if mine.ndim == 2 and mine.shape[1] < merged.shape[1]:
                        if not np.isnan(merged[:, mine.shape[1]:]).all():
                            failures.append(f"{name}: /grasps/{path} of {run_name} not padded with NaN")
                        merged = merged[:, :mine.shape[1]]
                    if not np.array_equal(mine, merged, equal_nan=mine.dtype.kind == "f"):
                        failures.append(f"{name}: /grasps/{path} rows of {run_name} differ from the run's")
                r1["grasps"].visititems(check)
        if m["object/file"][()].decode() != "meshes/" + name.split("__")[0] + ".obj":
            failures.append(f"{name}: /object/file {m['object/file'][()]}")
    if not os.path.exists(os.path.join(one, "meshes", name.split("__")[0] + ".obj")):
        failures.append(f"{name}: its mesh is not under meshes/")

# Two processes on one folder at once (each takes the jobs it can lock), then a third that
# finds everything done.
two = os.path.join(work, "two")
procs = [subprocess.Popen([qdgrasp, "dataset", "--out", two, "--resume", "--threads", "1"] + PLAN,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
outs = [p.communicate() for p in procs]
if any(p.returncode != 0 for p in procs):
    failures.append(f"two processes at once: exits {[p.returncode for p in procs]}\n{outs}")
r = run(["--out", two, "--resume"])
if "0 jobs run here, 4 already done" not in r.stdout:
    failures.append(f"a third process did not find every job done:\n{r.stdout}{r.stderr}")
compare(one, two, "two processes at once vs one")

# SIGKILL mid-job, then --resume (only --out: the plan is in the folder).
killed = os.path.join(work, "killed")
p = subprocess.Popen([qdgrasp, "dataset", "--out", killed, "--threads", "2"] + PLAN,
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
t0 = time.monotonic()
while time.monotonic() - t0 < 120:
    runs = os.path.join(killed, "runs")
    busy = [d for d in (os.listdir(runs) if os.path.isdir(runs) else [])
            if os.path.exists(os.path.join(runs, d, "checkpoint.bin"))
            and os.path.getsize(os.path.join(runs, d, "checkpoint.bin")) > 24
            and not os.path.exists(os.path.join(runs, d, "summary.json"))]
    if busy and any(os.path.exists(os.path.join(runs, d, "summary.json")) for d in os.listdir(runs)):
        break
    time.sleep(0.02)
p.kill()
p.wait()
status = run(["--status", "--out", killed])
if "incomplete" not in status.stdout:
    failures.append(f"--status after a kill mid-job shows no incomplete job:\n{status.stdout}")
r = run(["--out", killed, "--resume", "--threads", "1"])
if r.returncode != 0 or "(resumed)" not in r.stderr:
    failures.append(f"resume after SIGKILL: exit {r.returncode}, no job resumed\n{r.stderr}")
compare(one, killed, "killed mid-job and resumed vs one")

# Refusals: the same folder without --resume, another plan in it, --status of a folder that is not one.
for args, expected in [(["--out", one] + PLAN, "add --resume"),
                       (["--out", one, "--resume"] + PLAN[:-1] + ["60"], "another dataset"),
                       (["--status", "--out", work], "no dataset.yaml")]:
    r = run(args)
    if r.returncode != 2 or expected not in r.stderr:
        failures.append(f"dataset {' '.join(args)}: expected exit 2 and '{expected}', got {r.returncode}: {r.stderr}")

# An object table (a mesh in millimetres with its own mass) and a broken object among good ones:
# the broken one's job fails with the loader's message, the others complete.
broken = os.path.join(work, "broken.obj")
with open(broken, "w") as f:
    f.write("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
with open(os.path.join(work, "carton_mm.obj"), "w") as f:  # a 40 x 50 x 90 mm box, in millimetres
    for x in (-20, 20):
        for y in (-25, 25):
            for z in (-45, 45):
                f.write(f"v {x} {y} {z}\n")
    for a, b, c in [(1, 3, 4), (1, 4, 2), (5, 6, 8), (5, 8, 7), (1, 2, 6), (1, 6, 5),
                    (3, 7, 8), (3, 8, 4), (1, 5, 7), (1, 7, 3), (2, 4, 8), (2, 8, 6)]:
        f.write(f"f {a} {b} {c}\n")
table = os.path.join(work, "objects.csv")
with open(table, "w") as f:
    f.write("object,mass,units\nbuiltin:box,,\ncarton_mm.obj,0.12,mm\nbroken.obj,0.1,\n")
bad = os.path.join(work, "bad")
r = run(["--out", bad, "--objects", table, "--budget", "50", "--batch", "50"])
states = {row["name"].split("__")[0]: (row["status"], row["message"]) for row in index(bad)}
if r.returncode != 2 or states.get("box", ("",))[0] != "done" or states.get("broken", ("",))[0] != "failed" \
        or "broken.obj" not in states["broken"][1] or states.get("carton_mm", ("",))[0] != "done":
    failures.append(f"an object table with a broken object: exit {r.returncode}, states {states}\n{r.stderr}")
config = open(os.path.join(bad, "runs", "carton_mm__parallel__contact_me_scs__seed0", "config.yaml")).read()
if "object_mass: 0.12" not in config or "object_scale: 0.001" not in config:
    failures.append(f"the object table's mass and units did not reach the job's config.yaml:\n{config}")
print(f"object table: {states}")
bad_table = os.path.join(work, "objects_bad.csv")
with open(bad_table, "w") as f:
    f.write("object,weight\nbuiltin:box,1\n")
r = run(["--out", os.path.join(work, "bad2"), "--objects", bad_table])
if r.returncode != 2 or "unknown column 'weight'" not in r.stderr:
    failures.append(f"an object table with an unknown column: exit {r.returncode}: {r.stderr}")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
