"""Shared fixtures of the Python module's tests (run by ctest with PYTHONPATH=<build>/python and
QDGRASP_PROGRAM=<the built qdgrasp>)."""
import os
import subprocess
import sys

import pytest

import qdgrasp

# The run-folder comparison the program's own tests use (grasps.csv bytes, stats.csv but its
# timing columns, every grasps.h5 dataset).
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "cli"))


@pytest.fixture(scope="session")
def scene():
    return qdgrasp.load_hand("builtin:parallel"), qdgrasp.load_object("builtin:mug")


@pytest.fixture(scope="session")
def program():
    path = os.environ.get("QDGRASP_PROGRAM")
    if not path:
        pytest.skip("QDGRASP_PROGRAM not set (ctest sets it to the built qdgrasp)")
    return path


def run_program(program, *args):
    return subprocess.run([program, *map(str, args)], check=True, capture_output=True, text=True)
