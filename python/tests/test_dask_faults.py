"""Fault tolerance of the Dask Monte Carlo runner (issue 17 §3): a worker process killed hard in the
middle of a study. Dask's nanny restarts the worker and the scheduler runs its lost tasks again (the
chunks it was running and the finished chunks it held); because a chunk's result depends only on the
study seed and its sample range, the study completes bit for bit equal to the threaded run."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import rovbench
import rovbench.dask as rdask

# 300 s of the book's task (the default) with two controllers is ~5 ms a sample on one core: 2000
# samples in 40 chunks of 50 keep two workers busy for several seconds, long enough to kill one of
# them while chunks are still running and others are already finished.
STUDY = dict(samples=2000, controllers=["pid-p", "backstepping"], seed=11)
CHUNK = 50
TIMEOUT_S = 60.0


def assert_identical(a, b):
    """Every key of the result, exactly; wall_time_s (a timing) excepted."""
    assert set(a) == set(b)
    for key in sorted(set(a) - {"wall_time_s"}):
        if isinstance(a[key], np.ndarray):
            assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
            assert a[key].tobytes() == b[key].tobytes(), key
        else:
            assert a[key] == b[key], key


def _tasks_in_state(client, state):
    def count(dask_scheduler):
        return sum(ts.state == state for ts in dask_scheduler.tasks.values())

    return client.run_on_scheduler(count)


def _kill_a_busy_worker(client, done, record):
    """Waits until at least two chunks have finished and one is running, then SIGKILLs a worker
    process that is running a chunk. Records what it did (or why it could not) in `record`."""
    try:
        pids = client.run(os.getpid)  # {worker address: pid}
        record["pids_before"] = set(pids.values())
        deadline = time.monotonic() + TIMEOUT_S
        while time.monotonic() < deadline and not done.is_set():
            busy = [addr for addr, keys in client.processing().items() if keys]
            if _tasks_in_state(client, "memory") >= 2 and busy and busy[0] in pids:
                record["in_memory_at_kill"] = _tasks_in_state(client, "memory")
                record["killed_pid"] = pids[busy[0]]
                os.kill(pids[busy[0]], signal.SIGKILL)
                record["killed_at"] = time.monotonic()
                return
            time.sleep(0.05)
        record["error"] = "the study finished (or timed out) before a worker could be killed"
    except Exception as e:  # reported by the test, not lost in the thread
        record["error"] = repr(e)


def test_a_worker_killed_mid_study_changes_no_bit():
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed")
    local = rovbench.montecarlo(threads=2, **STUDY)
    cluster = client = None
    try:
        cluster = distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50
        )
        client = distributed.Client(cluster)
        client.wait_for_workers(2, timeout=TIMEOUT_S)
        done, record = threading.Event(), {}
        killer = threading.Thread(target=_kill_a_busy_worker, args=(client, done, record), daemon=True)
        killer.start()
        try:
            remote = rdask.run_montecarlo(client, chunk=CHUNK, **STUDY)
            finished_at = time.monotonic()
        finally:
            done.set()
            killer.join(TIMEOUT_S)
        assert "error" not in record, record.get("error")
        # The kill happened while the study was running, after some chunks had finished ...
        assert record["killed_at"] < finished_at
        assert record["in_memory_at_kill"] >= 2
        # ... and the nanny replaced the process: a new pid, the killed one gone.
        client.wait_for_workers(2, timeout=TIMEOUT_S)
        deadline = time.monotonic() + TIMEOUT_S
        while time.monotonic() < deadline:
            pids_after = set(client.run(os.getpid).values())
            if len(pids_after) == 2 and record["killed_pid"] not in pids_after:
                break
            time.sleep(0.1)
        assert record["killed_pid"] in record["pids_before"]
        assert record["killed_pid"] not in pids_after
        assert len(pids_after) == 2 and pids_after != record["pids_before"]
        assert_identical(local, remote)
        assert remote["first"] == 0 and remote["last"] == STUDY["samples"]
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
