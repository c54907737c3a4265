"""Env-steps per second of rovbench.VecEnv from Python (docs/learning.md#throughput), beside the C++
figure of the same work (BM_BatchSimulatorStep in build/<dir>/benchmarks/rovbench_bench).

Each step is one 0.01 s RK4 step of every env, the action mapping, the reward, the termination
checks and the observations, called as a learning loop calls it: env.step(actions) with a float64
array of num_envs x action_dim (precomputed, so that the figure is the environment's, not a policy's).
The figure is the median over repeats of (num_envs x steps) / wall time.

    PYTHONPATH=build/release/python /usr/bin/python3 benchmarks/vecenv_throughput.py [--num-envs 1024]
        [--steps 2000] [--repeats 7] [--observation state] [--action wrench] [--no-cpp]
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

import rovbench as rb


def python_rate(num_envs, steps, repeats, observation, action, task):
    env = rb.VecEnv(num_envs, task=task, observation=observation, action=action)
    rng = np.random.default_rng(1)
    table = [rng.uniform(-0.5, 0.5, (num_envs, env.single_action_space.shape[0])) for _ in range(16)]
    env.reset(seed=0)
    for k in range(200):  # warm-up: page faults, caches, the first autoresets' code paths
        env.step(table[k % 16])
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for k in range(steps):
            env.step(table[k % 16])
        rates.append(num_envs * steps / (time.perf_counter() - t0))
    return float(np.median(rates)), rates, env.instruction_set


def cpp_rate(num_envs, repeats):
    """items_per_second of BM_BatchSimulatorStep/num_envs (median of repeats), or None when the
    benchmark binary of this module's build tree is not there (64 and 1024 only)."""
    if num_envs not in (64, 1024):
        return None
    build = pathlib.Path(rb.__file__).resolve().parents[2]  # build/<dir>/python/rovbench/__init__.py
    exe = build / "benchmarks" / "rovbench_bench"
    if not os.access(exe, os.X_OK):
        return None
    r = subprocess.run([str(exe), f"--benchmark_filter=^BM_BatchSimulatorStep/{num_envs}$",
                        f"--benchmark_repetitions={repeats}", "--benchmark_format=json"],
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        return None
    runs = [b for b in json.loads(r.stdout)["benchmarks"] if b.get("run_type") == "iteration"]
    return float(np.median([b["items_per_second"] for b in runs])) if runs else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--observation", default="state")
    ap.add_argument("--action", default="wrench")
    ap.add_argument("--task", default="setpoint")
    ap.add_argument("--no-cpp", action="store_true", help="do not run the C++ benchmark beside it")
    args = ap.parse_args(argv)
    rate, rates, isa = python_rate(args.num_envs, args.steps, args.repeats, args.observation, args.action, args.task)
    print(f"VecEnv({args.num_envs}, task={args.task}, observation={args.observation}, action={args.action}) "
          f"on {isa}: {rate / 1e6:.2f} M env-steps/s from Python (median of {args.repeats}; "
          f"range {min(rates) / 1e6:.2f}-{max(rates) / 1e6:.2f}), {1e9 / rate:.0f} ns per env-step")
    cpp = None
    defaults = (args.task, args.observation, args.action) == ("setpoint", "state", "wrench")
    if not args.no_cpp and defaults:
        cpp = cpp_rate(args.num_envs, 3)
    if cpp:
        print(f"C++ BM_BatchSimulatorStep/{args.num_envs}: {cpp / 1e6:.2f} M env-steps/s (median of 3); "
              f"Python keeps {100 * rate / cpp:.0f} % of it")
    elif not args.no_cpp:
        print("(the C++ figure: rovbench_bench --benchmark_filter=BM_BatchSimulatorStep, default options only)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
