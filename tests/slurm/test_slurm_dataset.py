"""A dataset built by a Slurm job array equals the one built in one local process, and stays equal
when an array task is cancelled mid-run and submitted again.

usage: test_slurm_dataset.py QDGRASP SOURCE_DIR WORKDIR [ASSETS]
Starts a single-node Slurm on localhost (slurm_cluster.sh), builds 4 objects x 2 hands as an
array of 4 tasks through examples/slurm/submit.sh, waits, and compares every job's grasps.csv (bytes),
stats.csv (timing columns aside) and grasps.h5 datasets, and every merged grasps/*.h5, with the
local dataset's. Then it cancels one array task while its job is half done, resubmits that task,
merges again and compares again. With ASSETS, the same for its six YCB objects x the Panda and
the Allegro (docs/benchmarks.md). Exit 77 (skipped) when slurmd cannot start on this machine."""
import csv
import os
import re
import shutil
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "cli"))
from run_compare import compare_h5, compare_runs  # noqa: E402

qdgrasp, source, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
cluster = os.path.join(here, "slurm_cluster.sh")
submit = os.path.join(source, "examples", "slurm", "submit.sh")
array_script = os.path.join(source, "examples", "slurm", "dataset_array.sbatch")
merge_script = os.path.join(source, "examples", "slurm", "merge.sbatch")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
base = os.path.join(work, "slurm")

# A fourth object beside the three built-in ones: a bare mesh, as users bring them (a 4 x 5 x 9 cm
# box in OBJ, its mass from the default density).
mesh = os.path.join(work, "carton.obj")
with open(mesh, "w") as f:
    sx, sy, sz = 0.02, 0.025, 0.045
    for x in (-sx, sx):
        for y in (-sy, sy):
            for z in (-sz, sz):
                f.write(f"v {x} {y} {z}\n")
    for a, b, c in [(1, 3, 4), (1, 4, 2), (5, 6, 8), (5, 8, 7), (1, 2, 6), (1, 6, 5),
                    (3, 7, 8), (3, 8, 4), (1, 5, 7), (1, 7, 3), (2, 4, 8), (2, 8, 6)]:
        f.write(f"f {a} {b} {c}\n")
PLAN = ["--objects", "builtin:*", mesh, "--hands", "builtin:parallel", os.path.join(source, "tests", "data", "gentle_parallel.yaml"),
        "--methods", "contact_me_scs", "--seeds", "0", "--budget", "150", "--batch", "50"]
# With an assets folder (a benchmark, not the suite): its six YCB objects x the Panda and the Allegro.
if len(sys.argv) > 4:
    assets = os.path.abspath(sys.argv[4])
    PLAN = ["--objects", os.path.join(assets, "objects"), "--hands", "panda_2f", "allegro", "--assets", assets,
            "--methods", "contact_me_scs", "--seeds", "0", "--budget", "100", "--batch", "50"]
TASKS = 4

started = subprocess.run([cluster, "start", base], capture_output=True, text=True)
if started.returncode == 3:
    print("SKIPPED:", started.stderr.strip())
    sys.exit(77)
if started.returncode != 0:
    print(started.stdout, started.stderr)
    sys.exit(1)
env = dict(os.environ, SLURM_CONF=started.stdout.strip().splitlines()[-1], QDGRASP=qdgrasp)

failures = []


def job_state(job_id):
    out = subprocess.run(["scontrol", "show", "job", str(job_id)], capture_output=True, text=True, env=env).stdout
    return re.findall(r"JobState=(\w+)", out)


def wait_for(job_id, timeout=900):
    """Polls (sbatch --wait polls at 2, 10, 42 s...) until every task of job_id has ended."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        states = job_state(job_id)
        if states and all(s in ("COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY")
                          for s in states):
            return states
        time.sleep(0.5)
    raise RuntimeError(f"job {job_id} not done after {timeout} s: {job_state(job_id)}")


def compare_datasets(a, b, what):
    jobs = sorted(d for d in os.listdir(os.path.join(a, "runs")) if os.path.isdir(os.path.join(a, "runs", d)))
    problems = []
    with open(os.path.join(a, "index.csv"), newline="") as f:
        planned = len(list(csv.DictReader(f)))
    pairs = planned  # one method and one seed: a merged file per job
    if len(jobs) != planned:
        problems.append(f"{a}: {len(jobs)} job folders, {planned} planned")
    for job in jobs:
        problems += compare_runs(os.path.join(a, "runs", job), os.path.join(b, "runs", job))
    merged = sorted(os.listdir(os.path.join(a, "grasps")))
    if merged != sorted(os.listdir(os.path.join(b, "grasps"))) or len(merged) != pairs:
        problems.append(f"merged files differ: {merged} vs {sorted(os.listdir(os.path.join(b, 'grasps')))}")
    for name in merged:
        problems += compare_h5(os.path.join(a, "grasps", name), os.path.join(b, "grasps", name))
    with open(os.path.join(b, "index.csv")) as f:
        rows = f.read().splitlines()[1:]
    if len(rows) != planned or any(",done," not in r for r in rows):
        problems.append(f"{b}/index.csv: not every job done:\n" + "\n".join(rows))
    print(f"{what}: {len(jobs)} jobs and {len(merged)} merged files {'identical' if not problems else 'DIFFERENT'}")
    failures.extend(f"{what}: {p}" for p in problems)


try:
    local = os.path.join(work, "local")
    t0 = time.monotonic()
    subprocess.run([qdgrasp, "dataset", "--out", local, "--threads", "2"] + PLAN, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    print(f"local dataset, one process: {time.monotonic() - t0:.1f} s")

    # The array and its merge step, as a user submits them.
    array_dir = os.path.join(work, "array")
    t0 = time.monotonic()
    ids = subprocess.run([submit, array_dir, str(TASKS), "1", "--"] + PLAN, capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    array_id, merge_id = ids[-2], ids[-1]
    states = wait_for(array_id)
    merge_states = wait_for(merge_id)
    print(f"slurm array {array_id} ({states}) and merge {merge_id} ({merge_states}): {time.monotonic() - t0:.1f} s")
    if states != ["COMPLETED"] * TASKS or merge_states != ["COMPLETED"]:
        failures.append(f"array {states}, merge {merge_states}")
    compare_datasets(local, array_dir, "slurm array vs one process")

    # Cancel one array task while its job is mid-run, resubmit it, merge again.
    again = os.path.join(work, "cancelled")
    ids = subprocess.run([submit, again, str(TASKS), "1", "--"] + PLAN, capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    array_id, merge_id = ids[-2], ids[-1]
    with open(os.path.join(again, "index.csv"), newline="") as f:
        index_of = {row["name"]: int(row["job"]) for row in csv.DictReader(f)}  # written by --plan-only
    victim, cancelled_job = None, None
    t0 = time.monotonic()
    while victim is None and time.monotonic() - t0 < 300:
        runs = os.path.join(again, "runs")
        for job in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
            ck = os.path.join(runs, job, "checkpoint.bin")
            # A job with a generation or more done, and not finished.
            if os.path.exists(ck) and os.path.getsize(ck) > 24 and not os.path.exists(os.path.join(runs, job, "summary.json")):
                victim, cancelled_job = index_of[job] % TASKS, job  # job k is in shard k mod N
                break
        time.sleep(0.05)
    if victim is None:
        failures.append("no job caught mid-run to cancel")
    else:
        subprocess.run(["scancel", f"{array_id}_{victim}"], check=True, env=env)
        states = wait_for(array_id)
        subprocess.run(["scancel", merge_id], env=env)  # afterok can no longer be met
        print(f"cancelled task {victim} (job {cancelled_job} mid-run): array states {states}")
        resubmitted = subprocess.run(["sbatch", "--parsable", f"--array={victim}", "--cpus-per-task=1",
                                      f"--output={again}/slurm/%A_%a.out", array_script, again, str(TASKS)],
                                     capture_output=True, text=True, env=env, check=True).stdout.strip()
        merge_again = subprocess.run(["sbatch", "--parsable", f"--dependency=afterok:{resubmitted}",
                                      f"--output={again}/slurm/merge_%j.out", merge_script, again],
                                     capture_output=True, text=True, env=env, check=True).stdout.strip()
        final = wait_for(resubmitted), wait_for(merge_again)
        log = open(os.path.join(again, "slurm", f"{resubmitted}_{victim}.out")).read()
        print(f"resubmitted task {victim}: {final}; {'resumed' if '(resumed)' in log else 'NOT resumed'}")
        if "(resumed)" not in log:
            failures.append(f"the resubmitted task did not resume {cancelled_job}:\n{log}")
        compare_datasets(local, again, "cancelled + resubmitted vs one process")
finally:
    subprocess.run([cluster, "stop", base], env=env)

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
