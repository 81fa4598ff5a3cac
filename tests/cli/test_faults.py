"""Faults while a run writes its folder (issue 18): the output disk fills up or a file-size limit
is reached mid-run, the folder is not writable, a second run is started on a folder in use. Each
ends with an error naming the file and the system's reason (exit 2); the files already written
stay valid (whole CSV rows, a grasps.h5 that opens, no temporary files, no summary.json), and
`--resume` once there is room gives the dataset of a run never interrupted.

    test_faults.py QDGRASP WORK_DIR

A full disk is a small tmpfs, mounted when this process may mount (root); otherwise that case is
skipped with a message and the file-size limit (RLIMIT_FSIZE, any user) stands in for it.
"""
import csv
import os
import resource
import shutil
import subprocess
import sys
import time

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_compare import compare_runs  # noqa: E402

qdgrasp, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []
COMMON = ["--hand", "builtin:parallel", "--object", "builtin:mug", "--method", "contact_me_scs", "--budget", "200",
          "--batch", "50", "--threads", "2", "--seed", "5"]


def run(out, *extra, limit=None, check=False):
    def pre():  # the program itself ignores SIGXFSZ (examples/qdgrasp/run.cpp); only the limit is set
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return subprocess.run([qdgrasp, "run", "--out", out, *COMMON, *extra], capture_output=True, text=True,
                          preexec_fn=pre if limit else None, check=check, timeout=1200)


def valid_files(folder, what):
    """The folder of a run stopped by a fault: every file that is there is whole."""
    problems = []
    for name in ("grasps.csv", "stats.csv"):
        path = os.path.join(folder, name)
        if not os.path.exists(path):
            continue
        text = open(path).read()
        rows = list(csv.reader(text.splitlines()))
        if not text.endswith("\n") or len({len(r) for r in rows}) != 1:
            problems.append(f"{what}: {name} has a torn row")
    h5 = os.path.join(folder, "grasps.h5")
    if os.path.exists(h5):
        try:
            with h5py.File(h5, "r") as f:
                n = f["grasps/transforms"].shape[0]
            rows = sum(1 for _ in open(os.path.join(folder, "grasps.csv"))) - 1
            if n > rows:
                problems.append(f"{what}: grasps.h5 has {n} grasps, grasps.csv {rows}")
        except Exception as e:  # noqa: BLE001 - any failure to read is the finding
            problems.append(f"{what}: grasps.h5 does not open: {e}")
    left = [f for f in os.listdir(folder) if ".tmp" in f]
    if left:
        problems.append(f"{what}: temporary files left: {left}")
    if os.path.exists(os.path.join(folder, "summary.json")):
        problems.append(f"{what}: summary.json written by a run that failed")
    return problems


def expect_error(r, what, *words):
    if r.returncode != 2 or not all(w in r.stderr for w in words):
        failures.append(f"{what}: exit {r.returncode}, stderr {r.stderr.strip()[-400:]!r}, expected exit 2 and {words}")


ref = os.path.join(work, "ref")
run(ref, check=True)
checkpoint_size = os.path.getsize(os.path.join(ref, "checkpoint.bin"))

# 1. A file-size limit mid-run: each limit stops the run at another file and moment (the first
#    generation's grasps.h5, the checkpoint a few generations in, ...).
for fraction in (0.02, 0.3, 0.7):
    limit = int(fraction * checkpoint_size)
    folder = os.path.join(work, f"fsize_{fraction}")
    r = run(folder, limit=limit)
    expect_error(r, f"file-size limit {limit}", "File too large", folder)
    failures += valid_files(folder, f"file-size limit {limit}")
    if os.path.exists(os.path.join(folder, "checkpoint.bin")):
        resumed = subprocess.run([qdgrasp, "run", "--resume", folder], capture_output=True, text=True, timeout=600)
        if resumed.returncode != 0:
            failures.append(f"resume after the limit {limit}: exit {resumed.returncode}: {resumed.stderr[-300:]}")
        else:
            failures += [f"resumed after the limit {limit}: {p}" for p in compare_runs(ref, folder)]
    print(f"file-size limit {limit} B: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else '(no message)'}")


def mount(where, options):
    os.makedirs(where, exist_ok=True)
    return subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", where], capture_output=True).returncode == 0


# 2. The disk fills up (ENOSPC): a tmpfs smaller than the run needs, then remounted larger and resumed.
disk = os.path.join(work, "small_disk")
if mount(disk, f"size={max(64 * 1024, checkpoint_size // 2)}"):
    try:
        folder = os.path.join(disk, "run")
        r = run(folder)
        expect_error(r, "a full disk", "No space left on device", folder)
        failures += valid_files(folder, "a full disk")
        print(f"full disk: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else '(no message)'}")
        subprocess.run(["mount", "-o", "remount,size=256m", disk], check=True)
        resumed = subprocess.run([qdgrasp, "run", "--resume", folder], capture_output=True, text=True, timeout=600)
        if resumed.returncode != 0:
            failures.append(f"resume after the disk was enlarged: exit {resumed.returncode}: {resumed.stderr[-300:]}")
        else:
            failures += [f"resumed after a full disk: {p}" for p in compare_runs(ref, folder)]
    finally:
        subprocess.run(["umount", disk])
else:
    print("SKIP full disk: cannot mount a tmpfs here (not root); the file-size limit above stands in for it")

# 3. An output folder that cannot be written: on a read-only file system (root ignores modes), or
#    a folder without write permission (other users).
if os.geteuid() == 0:
    ro = os.path.join(work, "read_only")
    if mount(ro, "ro,size=1m"):
        try:
            expect_error(run(os.path.join(ro, "run")), "a read-only file system", "Read-only file system",
                         os.path.join(ro, "run"))
        finally:
            subprocess.run(["umount", ro])
    else:
        print("SKIP unwritable folder: cannot mount a read-only tmpfs")
else:
    locked = os.path.join(work, "no_write")
    os.makedirs(locked)
    os.chmod(locked, 0o555)
    expect_error(run(os.path.join(locked, "run")), "a folder without write permission", "Permission denied")
    existing = os.path.join(work, "no_write_existing")
    os.makedirs(existing)
    os.chmod(existing, 0o555)
    expect_error(run(existing), "a run folder without write permission", "Permission denied", existing)

# 4. Two runs started with the same --out: the second refuses, the first ends as if alone.
busy = os.path.join(work, "busy")
first = subprocess.Popen([qdgrasp, "run", "--out", busy, *COMMON], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
while not os.path.exists(os.path.join(busy, "checkpoint.bin")):
    time.sleep(0.02)
second = run(busy)
first.wait()
expect_error(second, "a second run on a folder in use", "another qdgrasp process is writing this run folder")
failures += [f"the first of two runs on one folder: {p}" for p in compare_runs(ref, busy)]

for f in failures:
    print("FAIL:", f)
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
