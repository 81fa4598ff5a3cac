"""Hostile and extreme inputs to the program (issue 18): each gets exit status 2 and a message
naming the file, the field or the value, and leaves nothing behind it should not.

    test_hostile.py QDGRASP WORK_DIR
"""
import os
import shutil
import subprocess
import sys

qdgrasp, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def expect(args, *words, what):
    r = subprocess.run([qdgrasp, *map(str, args)], capture_output=True, text=True, errors="replace", timeout=120)
    if r.returncode != 2 or not all(w in r.stderr for w in words):
        failures.append(f"{what}: exit {r.returncode}, stderr {r.stderr.strip()[-300:]!r}, expected exit 2 and {words}")
    return r


small = ["--batch", 5, "--budget", 5, "--threads", 1]

# --out is a file: refused before anything is written, the file untouched.
a_file = os.path.join(work, "a_file")
with open(a_file, "w") as f:
    f.write("keep me\n")
expect(["run", *small, "--out", a_file], a_file, "is a file, not a folder", what="--out a file")
if open(a_file).read() != "keep me\n":
    failures.append("--out a file: the file was changed")

# Sizes beyond sense.
expect(["run", "--batch", 5, "--budget", 10**18, "--out", os.path.join(work, "b")], "budget", "1000000000",
       what="--budget 1e18")
expect(["run", *small[:4], "--threads", 100000, "--out", os.path.join(work, "t")], "threads", "1024",
       what="--threads 100000")

# A configuration file that sets a key twice.
dup = os.path.join(work, "dup.yaml")
with open(dup, "w") as f:
    f.write("budget: 10\nbatch_size: 5\nbudget: 20\n")
expect(["run", "--config", dup, "--out", os.path.join(work, "d")], "dup.yaml", "'budget' is given twice",
       what="a key given twice")

# Commands that read a run, on a folder that is not one.
not_a_run = os.path.join(work, "not_a_run")
os.makedirs(not_a_run)
reference = os.path.join(work, "reference.csv")
with open(reference, "w") as f:
    f.write("x,y,z,fitness\n0,0,0.1,2\n")
expect(["coverage", "--run", not_a_run, "--reference", reference], not_a_run, "not a run folder",
       what="coverage on a folder that is not a run")
expect(["export", "--run", not_a_run, "--format", "isaac_grasp"], not_a_run, "not a run folder",
       what="export on a folder that is not a run")

# Paths: far too long, and not UTF-8.
long_out = os.path.join(work, "x" * 5000)
expect(["run", *small, "--out", long_out], "File name too long", what="a 5,000-character --out")
bad_name = os.path.join(work.encode(), b"obj\xff\xfe.obj")
r = subprocess.run([qdgrasp.encode(), b"run", *[str(a).encode() for a in small], b"--object", bad_name, b"--out",
                    os.path.join(work, "u").encode()], capture_output=True, timeout=120)
if r.returncode != 2 or b"obj\xff\xfe.obj" not in r.stderr:
    failures.append(f"a non-UTF-8 --object: exit {r.returncode}, stderr {r.stderr[-300:]!r}")

for f in failures:
    print("FAIL:", f)
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
