"""Shared fixtures of the Python tests (run by `make test` through CTest, or by hand:
PYTHONPATH=build/release/python ROVBENCH_CLI=build/release/rovbench /usr/bin/python3 -m pytest python/tests).
"""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo():
    """The repository root (vehicles/, examples/, scenarios/)."""
    return REPO


@pytest.fixture(scope="session")
def cli():
    """Runs the rovbench command-line binary (ROVBENCH_CLI, else build/release/rovbench) and
    returns its CompletedProcess; the tests compare the module with what the CLI writes."""
    path = os.environ.get("ROVBENCH_CLI") or str(REPO / "build" / "release" / "rovbench")
    if not os.access(path, os.X_OK):
        pytest.fail(f"the rovbench binary {path} is missing: build it, or set ROVBENCH_CLI")

    def run(*args, check=True):
        r = subprocess.run([path, *map(str, args)], capture_output=True, text=True, timeout=120)
        if check and r.returncode != 0:
            pytest.fail(f"rovbench {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
        return r

    return run
