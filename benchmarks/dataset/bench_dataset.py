"""What `qdgrasp dataset` and the checkpoints cost (docs/benchmarks.md "Datasets and checkpoints").

usage: bench_dataset.py QDGRASP WORKDIR [--assets DIR] [--objects ...] [--hands ...] [--method M]
                        [--budget N] [--batch B] [--threads T] [--repeats R]
1. The jobs of a dataset run one by one as separate `qdgrasp run` processes (wall time of each
   process, summed), then as one `qdgrasp dataset` process, alternated: the dataset's cost over
   its runs, and its own overhead beside its runs (what it does besides run them).
2. From the dataset's run folders: the time the runs spent writing their checkpoints against their
   wall time, and the checkpoint's bytes per evaluation.
3. The replay: `qdgrasp run --resume` of a completed run (every generation replayed, none
   simulated) against the run's own wall time.
Prints one JSON line."""
import argparse
import json
import os
import shutil
import subprocess
import time

p = argparse.ArgumentParser()
p.add_argument("qdgrasp")
p.add_argument("work")
p.add_argument("--assets", default="")
p.add_argument("--objects", nargs="+", default=["builtin:*"])
p.add_argument("--hands", nargs="+", default=["builtin:parallel"])
p.add_argument("--method", default="contact_me_scs")
p.add_argument("--budget", type=int, default=2000)
p.add_argument("--batch", type=int, default=500)
p.add_argument("--threads", type=int, default=1)
p.add_argument("--repeats", type=int, default=2)
a = p.parse_args()
shutil.rmtree(a.work, ignore_errors=True)
os.makedirs(a.work)
common = ["--budget", str(a.budget), "--batch", str(a.batch)] + (["--assets", a.assets] if a.assets else [])
plan = ["--objects"] + a.objects + ["--hands"] + a.hands + ["--methods", a.method, "--seeds", "0"] + common

# The plan alone, to know the jobs' objects and hands as the dataset resolves them.
plan_dir = os.path.join(a.work, "plan")
subprocess.run([a.qdgrasp, "dataset", "--out", plan_dir, "--plan-only"] + plan, check=True, stdout=subprocess.DEVNULL)
import csv  # noqa: E402
with open(os.path.join(plan_dir, "index.csv"), newline="") as f:
    jobs = list(csv.DictReader(f))

# 1. Separate processes and one dataset process, the same jobs, alternated `--repeats` times (this
# VM's speed drifts; alternating shares the drift). The dataset process also says how long its
# run() calls took: its own overhead beside them (planning, checks, locks, index, merge).
import re  # noqa: E402
separate, together, inside = [], [], []
dataset_dir = os.path.join(a.work, "dataset")
for rep in range(a.repeats):
    total = 0.0
    for j in jobs:
        t0 = time.monotonic()
        subprocess.run([a.qdgrasp, "run", "--object", j["object"], "--hand", j["hand"], "--method", j["method"],
                        "--seed", j["seed"], "--threads", str(a.threads), "--out",
                        os.path.join(a.work, "separate", j["name"])] + common,
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        total += time.monotonic() - t0
    separate.append(total)
    shutil.rmtree(dataset_dir, ignore_errors=True)
    t0 = time.monotonic()
    out = subprocess.run([a.qdgrasp, "dataset", "--out", dataset_dir, "--threads", str(a.threads)] + plan, check=True,
                         capture_output=True, text=True).stdout
    together.append(time.monotonic() - t0)
    inside.append(float(re.search(r"\(([-0-9.]+)% over the runs' own", out).group(1)))

# 2. Checkpoint cost, from the runs' own accounts.
wall = ck = 0.0
ck_bytes = evaluations = 0
for j in jobs:
    d = os.path.join(dataset_dir, "runs", j["name"])
    s = json.load(open(os.path.join(d, "summary.json")))
    wall += s["wall_seconds"]
    ck += s["seconds"]["checkpoint"]
    ck_bytes += os.path.getsize(os.path.join(d, "checkpoint.bin"))
    evaluations += s["evaluations_all"]

# 3. Replay of the first job, every generation from the checkpoint.
first = os.path.join(dataset_dir, "runs", jobs[0]["name"])
original = json.load(open(os.path.join(first, "summary.json")))["wall_seconds"]
t0 = time.monotonic()
subprocess.run([a.qdgrasp, "run", "--resume", first, "--threads", str(a.threads)], check=True,
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
replay = time.monotonic() - t0

print(json.dumps({
    "jobs": len(jobs), "budget": a.budget, "threads": a.threads,
    "separate_runs_seconds": [round(x, 2) for x in separate], "dataset_seconds": [round(x, 2) for x in together],
    "dataset_over_separate_percent": [round(100.0 * (t - x) / x, 2) for t, x in zip(together, separate)],
    "dataset_overhead_beside_its_runs_percent": inside,
    "runs_wall_seconds": round(wall, 2), "checkpoint_seconds": round(ck, 3),
    "checkpoint_percent_of_run": round(100.0 * ck / wall, 3),
    "checkpoint_bytes_per_evaluation": round(ck_bytes / max(evaluations, 1), 1),
    "replay_seconds_whole_run": round(replay, 2), "that_run_wall_seconds": round(original, 2),
}))
