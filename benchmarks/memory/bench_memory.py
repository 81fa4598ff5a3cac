"""Peak memory (issue 18): a long run and a large mesh, measured from outside the process.

    bench_memory.py QDGRASP [--evaluations 100000] [--triangles 1000000] [--threads 2] [--work DIR]
                            [--resume] [--skip-run] [--skip-mesh]

1. A run of --evaluations valid evaluations (built-in hand and mug, contact_me_scs, the
   program's defaults otherwise): the resident memory of the process (VmRSS) sampled every
   0.5 s beside stats.csv, so each sample has the generation and the dataset size (successes)
   of that moment. Printed: the peak (VmHWM), the memory after the first generation, and the
   growth per generation and per dataset grasp of a least-squares line through the samples of
   the second half of the run: what the run keeps beyond the dataset itself. With --resume the run
   of an earlier call (stopped: a session ended, a kill) is continued from its checkpoint
   (`qdgrasp run --resume`) and measured in the new process, which reads the whole dataset
   back: its peak is the peak of a run holding that many records; the growth is of its part.
2. A UV sphere of --triangles triangles (OBJ) loaded as the object of a one-generation run: the
   peak of the program and of its mesh-reader process, and the wall time, against the same for
   a 20,000-triangle sphere.
One JSON line per measurement; the figures are in docs/benchmarks.md.
"""
import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import time

import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("qdgrasp")
parser.add_argument("--evaluations", type=int, default=100_000)
parser.add_argument("--triangles", type=int, default=1_000_000)
parser.add_argument("--threads", type=int, default=2)
parser.add_argument("--work", default="bench_memory_work")
parser.add_argument("--skip-run", action="store_true")
parser.add_argument("--skip-mesh", action="store_true")
parser.add_argument("--resume", action="store_true", help="continue the run left in --work")
args = parser.parse_args()
if not args.resume:
    shutil.rmtree(args.work, ignore_errors=True)
os.makedirs(args.work, exist_ok=True)


def status_kb(pid, field):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def stats_rows(path):
    try:
        lines = open(path).read().splitlines()
    except OSError:
        return []
    if len(lines) < 2:
        return []
    head = lines[0].split(",")
    return [dict(zip(head, l.split(","))) for l in lines[1:] if l.count(",") == len(head) - 1]


if not args.skip_run:
    out = os.path.join(args.work, "run")
    cmd = [args.qdgrasp, "run", "--hand", "builtin:parallel", "--object", "builtin:mug", "--method", "contact_me_scs",
           "--budget", str(args.evaluations), "--threads", str(args.threads), "--seed", "0", "--out", out]
    resumed_at, rows_before = None, 0
    if args.resume:
        rows = stats_rows(os.path.join(out, "stats.csv"))
        if not rows:
            sys.exit(f"--resume: no run to continue in {out}")
        resumed_at, rows_before = int(rows[-1]["evaluations"]), len(rows)
        cmd = [args.qdgrasp, "run", "--resume", out, "--threads", str(args.threads)]
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    samples, peak = [], 0
    while p.poll() is None:
        rss = status_kb(p.pid, "VmRSS")
        hwm = status_kb(p.pid, "VmHWM")
        rows = stats_rows(os.path.join(out, "stats.csv"))
        if rss is not None and len(rows) > rows_before:  # a generation of this process has ended
            last = rows[-1]
            samples.append((int(last["generation"]), int(last["dataset_size"]), int(last["evaluations"]), rss))
        peak = max(peak, hwm or 0)
        time.sleep(0.5)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"the run failed: exit {p.returncode}")
    rows = stats_rows(os.path.join(out, "stats.csv"))
    gens, succ, evals, rss = (np.array(c, dtype=float) for c in zip(*samples))
    half = gens >= gens.min() + (gens.max() - gens.min()) / 2
    per_gen = np.polyfit(gens[half], rss[half], 1)[0] if half.sum() > 2 else float("nan")
    per_grasp = np.polyfit(succ[half], rss[half], 1)[0] if half.sum() > 2 else float("nan")
    first = rss[gens == gens.min()].min()
    print(json.dumps({
        "measure": "run", "resumed_at_valid_evaluations": resumed_at, "valid_evaluations": int(rows[-1]["evaluations"]), "evaluations_all": int(rows[-1]["evaluations_all"]),
        "generations": len(rows), "dataset_grasps": int(rows[-1]["dataset_size"]), "wall_s": round(wall, 1),
        "peak_rss_mb": round(peak / 1024, 1), "rss_first_generation_mb": round(first / 1024, 1),
        "rss_last_mb": round(rss[-1] / 1024, 1), "growth_kb_per_generation": round(per_gen, 2),
        "growth_bytes_per_dataset_grasp": round(per_grasp * 1024, 1),
        "grasps_h5_mb": round(os.path.getsize(os.path.join(out, "grasps.h5")) / 2**20, 1),
        "checkpoint_mb": round(os.path.getsize(os.path.join(out, "checkpoint.bin")) / 2**20, 1)}), flush=True)


def sphere_obj(triangles, path, radius=0.04):
    n = max(3, int(np.sqrt(triangles / 2)))
    m = n
    th = np.linspace(0, np.pi, n + 1)[1:-1]
    ph = np.linspace(0, 2 * np.pi, m, endpoint=False)
    TH, PH = np.meshgrid(th, ph, indexing="ij")
    v = np.stack([radius * np.sin(TH) * np.cos(PH), radius * np.sin(TH) * np.sin(PH), radius * np.cos(TH)], -1).reshape(-1, 3)
    v = np.vstack([[0, 0, radius], v, [0, 0, -radius]])
    j = np.arange(m)

    def idx(i, k):
        return 1 + i * m + (k % m)
    faces = [np.stack([np.zeros(m, int), idx(0, j), idx(0, j + 1)], -1)]
    for i in range(n - 2):
        a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
        faces += [np.stack([a, b, c], -1), np.stack([a, c, d], -1)]
    faces.append(np.stack([idx(n - 2, j), np.full(m, len(v) - 1), idx(n - 2, j + 1)], -1))
    f = np.vstack(faces)
    with open(path, "w") as o:
        np.savetxt(o, v, fmt="v %.7f %.7f %.7f")
        np.savetxt(o, f + 1, fmt="f %d %d %d")
    return len(v), len(f)


if not args.skip_mesh:
    for triangles in (20_000, args.triangles):
        mesh = os.path.join(args.work, f"sphere_{triangles}.obj")
        nv, nt = sphere_obj(triangles, mesh)
        out = os.path.join(args.work, f"mesh_{triangles}")
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t0 = time.monotonic()
        p = subprocess.Popen([args.qdgrasp, "run", "--object", mesh, "--mass", "0.1", "--budget", "1", "--batch", "1",
                              "--threads", "1", "--out", out], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        peak = 0
        while p.poll() is None:
            peak = max(peak, status_kb(p.pid, "VmHWM") or 0)
            time.sleep(0.05)
        wall = time.monotonic() - t0
        largest_child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss  # the largest of the program and its reader
        print(json.dumps({"measure": "mesh", "triangles": nt, "vertices": nv, "file_mb": round(os.path.getsize(mesh) / 2**20, 1),
                          "exit": p.returncode, "wall_s": round(wall, 1), "program_peak_rss_mb": round(peak / 1024, 1),
                          "largest_process_peak_rss_mb": round(max(largest_child, before) / 1024, 1),
                          "message": p.stderr.read().strip().splitlines()[-1:]}), flush=True)
