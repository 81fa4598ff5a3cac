"""`qdgrasp run --resume` after SIGKILL at random moments gives the dataset of the run that was
never interrupted: grasps.csv byte for byte, stats.csv in every column but the timings, every
grasps.h5 dataset, evaluations.csv but its timing column.

usage: test_resume.py QDGRASP WORKDIR [KILLS]
Each method runs once uninterrupted, then again killed with SIGKILL after a random delay (anywhere
from the scene's loading to the files' final writing), resumed, killed again, ..., and finally
resumed to completion."""
import json
import os
import random
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_compare import compare_runs  # noqa: E402

qdgrasp, work = sys.argv[1], sys.argv[2]
kills_main = int(sys.argv[3]) if len(sys.argv) > 3 else 10
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
rng = random.Random(20261220)

# (method, extra flags, kills): the paper's ME_scs with many kills, then an explore method
# (bandit, curiosity, cell rules), CMA-MAE (CMA-ES states) and the seed's random loop (repeats).
CASES = [
    ("contact_me_scs", ["--evaluations"], kills_main),
    ("contact_explore", [], 2),
    ("contact_cma_mae", [], 2),
    ("contact_rand", ["--seed-random-baseline"], 2),
]
COMMON = ["--hand", "builtin:parallel", "--object", "builtin:mug", "--budget", "300", "--batch", "50",
          "--threads", "2", "--seed", "3"]

failures = []
for method, extra, kills in CASES:
    ref = os.path.join(work, method + "_ref")
    t0 = time.monotonic()
    subprocess.run([qdgrasp, "run", "--method", method, "--out", ref] + COMMON + extra, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t_ref = time.monotonic() - t0
    run = os.path.join(work, method + "_killed")
    args = [qdgrasp, "run", "--method", method, "--out", run] + COMMON + extra
    done, killed_at = False, []
    for k in range(kills):
        # Short enough that most kills land before the run is done (a resumed attempt replays
        # the completed generations in a fraction of a second and continues).
        delay = rng.uniform(0.02, 0.3) * t_ref
        p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            p.wait(timeout=delay)
            done = p.returncode == 0  # finished before the kill came
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            killed_at.append(round(delay, 2))
        if done:
            break
        # The first attempt may be killed before its first generation: then there is nothing to
        # resume from, and the run starts again.
        if os.path.exists(os.path.join(run, "checkpoint.bin")) and os.path.exists(os.path.join(run, "config.yaml")):
            args = [qdgrasp, "run", "--resume", run, "--threads", str(rng.choice([1, 2]))]
    if not done:
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    problems = compare_runs(ref, run)
    summary = json.load(open(os.path.join(run, "summary.json")))
    ref_summary = json.load(open(os.path.join(ref, "summary.json")))
    for key in ("evaluations", "evaluations_all", "successes", "robust", "success_cells", "dataset_size"):
        if summary[key] != ref_summary[key]:
            problems.append(f"summary.json {key}: {summary[key]} resumed, {ref_summary[key]} uninterrupted")
    print(f"{method}: uninterrupted {t_ref:.1f} s; killed at {killed_at} s; "
          f"{'identical' if not problems else 'DIFFERENT'}")
    failures += [f"{method}: {p}" for p in problems]

# A second process on a run folder in use (a --resume while the run still runs) is refused, and
# the running one is untouched.
busy = os.path.join(work, "busy")
first = subprocess.Popen([qdgrasp, "run", "--method", "contact_me_scs", "--out", busy] + COMMON + CASES[0][1],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
while not os.path.exists(os.path.join(busy, "checkpoint.bin")) or os.path.getsize(os.path.join(busy, "checkpoint.bin")) <= 24:
    time.sleep(0.05)
second = subprocess.run([qdgrasp, "run", "--resume", busy], capture_output=True, text=True)
if second.returncode != 2 or "another qdgrasp process is writing this run folder" not in second.stderr:
    failures.append(f"a --resume into a running run was not refused: {second.returncode}, {second.stderr.strip()}")
first.wait()
failures += [f"the run beside a refused --resume: {p}" for p in compare_runs(os.path.join(work, "contact_me_scs_ref"), busy)]

# A finished run extended with --resume --budget gives the run asked for the larger budget from
# the start (the budget only decides after which generation a run stops): an explore method and
# CMA-MAE, whose states (bandit, CMA-ES) must go on across the old budget's last generation.
for method in ("contact_explore", "contact_cma_mae"):
    short = os.path.join(work, method + "_extended")
    budget_at = COMMON.index("--budget") + 1
    subprocess.run([qdgrasp, "run", "--method", method, "--out", short] + COMMON[:budget_at] + ["120"] + COMMON[budget_at + 1:],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run([qdgrasp, "run", "--resume", short, "--budget", "300", "--threads", "1"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    problems = compare_runs(os.path.join(work, method + "_ref"), short)
    if json.load(open(os.path.join(short, "summary.json")))["budget"] != 300:
        problems.append("summary.json: budget not 300")
    print(f"{method}: budget 120, then --resume --budget 300: {'identical' if not problems else 'DIFFERENT'}")
    failures += [f"{method} extended: {p}" for p in problems]

# A folder written by another qdgrasp version: its config.yaml lacks a knob added since (here
# explore.robust_reward, at its default), and its checkpoint is keyed by that text. --resume
# replays it, checks every genome, and goes on under this version's config.yaml and key: a second
# --resume works too.
def recorded_key(text):
    """io::run_key_of_recorded_config: FNV-1a 64 with the budget and thread lines normalised."""
    lines = ["budget: 1" if l.startswith("budget:") else "threads: 0" if l.startswith("threads:") else l
             for l in text.split("\n")]
    h = 1469598103934665603
    for b in "\n".join(lines).encode():
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def header_key(folder):
    with open(os.path.join(folder, "checkpoint.bin"), "rb") as f:
        return int.from_bytes(f.read(24)[16:24], "little")


older = os.path.join(work, "contact_explore_older")
shutil.copytree(os.path.join(work, "contact_explore_ref"), older)
config_path = os.path.join(older, "config.yaml")
with open(config_path) as f:
    current = f.read()
if header_key(older) != recorded_key(current):
    failures.append("the checkpoint's key is not the key of its config.yaml's text")
knob = "  robust_reward: 1\n"
if knob not in current:
    failures.append(f"config.yaml lacks {knob.strip()!r}: the test needs another knob")
old_text = current.replace(knob, "")
with open(config_path, "w") as f:
    f.write(old_text)
with open(os.path.join(older, "checkpoint.bin"), "r+b") as f:
    f.seek(16)
    f.write(recorded_key(old_text).to_bytes(8, "little"))
for attempt in ("first", "second"):
    r = subprocess.run([qdgrasp, "run", "--resume", older, "--threads", "1"], capture_output=True, text=True)
    if r.returncode != 0:
        failures.append(f"{attempt} --resume of an older version's folder: status {r.returncode}, {r.stderr.strip()}")
        break
    with open(config_path) as f:
        now = f.read()
    if now != current.replace("threads: 2", "threads: 1") or header_key(older) != recorded_key(current):
        failures.append(f"{attempt} --resume of an older version's folder: config.yaml or the checkpoint's key not this version's")
    failures += [f"older version's folder, {attempt} --resume: {p}" for p in compare_runs(os.path.join(work, "contact_explore_ref"), older)]
print(f"an older version's folder resumed: {'ok' if not any('older' in f for f in failures) else 'FAILED'}")

# A checkpoint of another configuration is refused, naming the file; so is a lowered budget.
bad = os.path.join(work, "contact_me_scs_killed")
with open(os.path.join(bad, "config.yaml")) as f:
    text = f.read()
r = subprocess.run([qdgrasp, "run", "--resume", bad, "--budget", "10"], capture_output=True, text=True)
if r.returncode != 2 or "config.yaml: budget 300 cannot be lowered" not in r.stderr:
    failures.append(f"--resume with a lower --budget was not refused: status {r.returncode}, {r.stderr.strip()}")
r = subprocess.run([qdgrasp, "run", "--resume", bad, "--seed", "4"], capture_output=True, text=True)
if r.returncode != 2 or "--seed" not in r.stderr:
    failures.append(f"--resume with --seed was not refused: status {r.returncode}, {r.stderr.strip()}")
with open(os.path.join(bad, "config.yaml"), "w") as f:
    f.write(text.replace("seed: 3", "seed: 4"))
r = subprocess.run([qdgrasp, "run", "--resume", bad], capture_output=True, text=True)
if r.returncode != 2 or "checkpoint.bin" not in r.stderr or "another configuration" not in r.stderr:
    failures.append(f"an edited config.yaml was not refused: status {r.returncode}, {r.stderr.strip()}")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
