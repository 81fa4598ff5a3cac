"""What `qdgrasp dataset` and the checkpoints cost (docs/benchmarks.md "Datasets and checkpoints").

usage: bench_dataset.py QDGRASP WORKDIR [--assets DIR] [--objects ...] [--hands ...] [--method M]
                        [--budget N] [--batch B] [--threads T]
1. The jobs of a dataset run one by one as separate `qdgrasp run` processes (wall time of each
   process, summed), then as one `qdgrasp dataset` process: the dataset's overhead over its runs.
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

# 1. Separate processes, then one dataset process, the same jobs.
separate = 0.0
for j in jobs:
    t0 = time.monotonic()
    subprocess.run([a.qdgrasp, "run", "--object", j["object"], "--hand", j["hand"], "--method", j["method"],
                    "--seed", j["seed"], "--threads", str(a.threads), "--out", os.path.join(a.work, "separate", j["name"])]
                   + common, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    separate += time.monotonic() - t0
dataset_dir = os.path.join(a.work, "dataset")
t0 = time.monotonic()
subprocess.run([a.qdgrasp, "dataset", "--out", dataset_dir, "--threads", str(a.threads)] + plan, check=True,
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
together = time.monotonic() - t0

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
    "separate_runs_seconds": round(separate, 2), "dataset_seconds": round(together, 2),
    "dataset_overhead_percent": round(100.0 * (together - separate) / separate, 2),
    "runs_wall_seconds": round(wall, 2), "checkpoint_seconds": round(ck, 3),
    "checkpoint_percent_of_run": round(100.0 * ck / wall, 3),
    "checkpoint_bytes_per_evaluation": round(ck_bytes / max(evaluations, 1), 1),
    "replay_seconds_whole_run": round(replay, 2), "that_run_wall_seconds": round(original, 2),
}))
