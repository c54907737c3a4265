"""Monte Carlo studies on a Dask cluster (Debian's python3-distributed).

A study is cut into chunks of consecutive samples; each chunk is one task that calls
``rovbench.montecarlo(first=a, last=b, threads=1, ...)`` on a worker, and the parts are joined in
sample order. Sample i depends only on the study seed and i, so the joined result is the same, bit
for bit, as one local run of the whole study (tests/test_montecarlo.py checks it on a local cluster).

Everything a task needs travels with it: pass the scenario and uncertainty as text
(``scenario_yaml=``, ``uncertainty_yaml=``) or as paths every worker can read; a ``rovbench.Vehicle``
pickles.
"""

import math

import numpy as np

_PER_SAMPLE = ("index", "sample_seed", "drawn", "ok", "values")
_SAME = ("samples", "seed", "controllers", "metrics", "metric_units", "parameters", "parameter_units")


def _run_chunk(first, last, options):
    import rovbench  # on the worker

    return rovbench.montecarlo(first=first, last=last, threads=1, **options)


def chunks(samples, chunk):
    """The ranges [first, last) of `chunk` samples (the last one shorter) covering 0 .. samples-1."""
    if samples < 1 or chunk < 1:
        raise ValueError(f"chunks: samples ({samples}) and chunk ({chunk}) must be >= 1")
    return [(a, min(a + chunk, samples)) for a in range(0, samples, chunk)]


def concatenate(parts):
    """Joins results of consecutive ranges of one study into the result of their union.

    Raises ValueError when they are not consecutive or not parts of the same study."""
    if not parts:
        raise ValueError("concatenate: no parts")
    parts = sorted(parts, key=lambda p: p["first"])
    for a, b in zip(parts, parts[1:]):
        if a["last"] != b["first"]:
            raise ValueError(f"concatenate: range [{a['first']}, {a['last']}) is not followed by [{b['first']}, ...)")
        for key in _SAME:
            if a[key] != b[key]:
                raise ValueError(f"concatenate: the parts differ in '{key}'")
    out = dict(parts[0])
    out["last"] = parts[-1]["last"]
    for key in _PER_SAMPLE:
        out[key] = np.concatenate([p[key] for p in parts])
    out["reason"] = [row for p in parts for row in p["reason"]]
    out["wall_time_s"] = sum(p["wall_time_s"] for p in parts)
    return out


def run_montecarlo(client, samples=100, chunk=None, **options):
    """The study ``rovbench.montecarlo(samples=samples, **options)`` on the cluster of `client`.

    chunk: samples per task; by default the study is cut into four tasks per worker thread, enough
    to balance the load without making the scheduler's overhead (a few ms a task) count. Returns the
    same dict as rovbench.montecarlo for the whole study; wall_time_s is the sum of the tasks' times.
    """
    if "first" in options or "last" in options or "threads" in options:
        raise ValueError("run_montecarlo: the chunks set first, last and threads")
    if chunk is None:
        threads = sum(client.nthreads().values()) or 1
        chunk = max(1, math.ceil(samples / (4 * threads)))
    futures = [
        client.submit(_run_chunk, a, b, dict(options, samples=samples), pure=False) for a, b in chunks(samples, chunk)
    ]
    return concatenate(client.gather(futures))
