"""Throughput of a Monte Carlo study on a local Dask cluster against the threaded run on the same
cores (issue 8's target: at least 80 %). `make bench-dask`; prints the medians of --repeats runs.

    PYTHONPATH=build/release/python /usr/bin/python3 benchmarks/dask_throughput.py [--samples N]
"""

import argparse
import os
import statistics
import time

import rovbench
import rovbench.dask as rdask


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=256, help="samples of the 300 s PID-P task (256)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2, help="cores to use (all)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    from distributed import Client, LocalCluster

    study = dict(samples=args.samples, controllers=["pid-p"], seed=1)
    threaded, dask = [], []
    with LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster, Client(cluster) as client:
        client.run(lambda: __import__("rovbench"))  # import once on every worker, outside the timing
        for _ in range(args.repeats):
            t = time.perf_counter()
            local = rovbench.montecarlo(threads=args.workers, **study)
            threaded.append(args.samples / (time.perf_counter() - t))
            t = time.perf_counter()
            remote = rdask.run_montecarlo(client, **study)
            dask.append(args.samples / (time.perf_counter() - t))
            assert local["values"].tobytes() == remote["values"].tobytes(), "results differ"
    mt, md = statistics.median(threaded), statistics.median(dask)
    print(f"{args.samples} samples of the 300 s PID-P task on {args.workers} cores (medians of {args.repeats}):")
    print(f"  threaded: {mt:8.1f} samples/s  ({10000 / mt:6.1f} s per 10,000)")
    print(f"  dask:     {md:8.1f} samples/s  ({10000 / md:6.1f} s per 10,000)")
    print(f"  dask / threaded = {md / mt:.1%} (target >= 80 %); results identical")


if __name__ == "__main__":
    main()
