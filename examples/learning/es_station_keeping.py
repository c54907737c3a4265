"""Station keeping learnt by evolution strategies over rovbench.VecEnv (docs/learning.md).

The policy is linear in the error observation (observation="error": the body-frame position error,
the roll, pitch and yaw errors and the body velocity, 12 numbers) with a bias, a = W o + b (6 x 13
parameters, normalised wrench actions that the env clips to [-1, 1]), started at zero (no thrust).
It is trained by OpenAI-style evolution strategies (Salimans et al. 2017): each iteration draws P
Gaussian perturbations eps_k of the parameters and flies theta + sigma eps_k and theta - sigma eps_k
(antithetic pairs) in 2P envs of one VecEnv for one episode each; the returns, turned into centred
ranks, weight the perturbations into a gradient estimate that Adam follows.

The task: hold the origin pose from a random start (+-1 m north and east, +-0.5 m down, +-0.5 rad
of yaw) in a 0.15 m/s current, with the env's reward (the quadratic cost of the distance, attitude
error, velocity and action). The run reports the mean return of the initial and the learnt policy on
the same evaluation episodes (another seed), and how far the learnt policy strays from the pose over
the last third of a 30 s episode.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/learning/es_station_keeping.py [--quick] [--json out.json]
"""

import argparse
import json
import sys
import time

import numpy as np

import rovbench as rb

OBS, ACT = 12, 6
CURRENT = [0.12, 0.09, 0.0]  # 0.15 m/s towards north-east by east [m/s]


def make_env(num_envs, seed, steps):
    return rb.VecEnv(num_envs, task="station-keeping", observation="error", seed=seed,
                     current_ned_m_s=CURRENT, max_episode_steps=steps)


def actions(theta, obs):
    """a = W o + b for per-env parameters theta (N x 78) and observations obs (N x 12)."""
    w = theta[:, :OBS * ACT].reshape(-1, ACT, OBS)
    return np.einsum("nij,nj->ni", w, obs) + theta[:, OBS * ACT:]


def episode_returns(env, theta, seed=None):
    """The return of each env's first episode under its parameters (rows of theta) and, per env, the
    largest distance from the target over the episode's last third [m]."""
    obs, _ = env.reset(seed=seed)
    n, steps = env.num_envs, env.max_episode_steps
    returns = np.full(n, np.nan)
    worst = np.zeros(n)
    for k in range(steps):
        obs, _, terminated, truncated, info = env.step(actions(theta, obs))
        last = obs
        if info:  # an ended env's row is its next episode's start: its last observation is in info
            last = obs.copy()
            ended = info["_final_observation"]
            last[ended] = np.stack(info["final_observation"][ended])
        if k >= 2 * steps // 3:
            worst = np.maximum(worst, np.linalg.norm(last[:, :3], axis=1))  # |R^T (p_d - p)| = |p_d - p|
        if info:
            for e in np.flatnonzero(info["_final_info"]):
                if np.isnan(returns[e]):
                    returns[e] = info["final_info"][e]["episode"]["r"]
                    if terminated[e]:
                        worst[e] = np.inf
    return returns, worst


class Adam:
    def __init__(self, size, lr, beta1=0.9, beta2=0.999):
        self.lr, self.b1, self.b2 = lr, beta1, beta2
        self.m, self.v, self.t = np.zeros(size), np.zeros(size), 0

    def ascent(self, g):
        self.t += 1
        self.m = self.b1 * self.m + (1 - self.b1) * g
        self.v = self.b2 * self.v + (1 - self.b2) * g * g
        mh = self.m / (1 - self.b1**self.t)
        vh = self.v / (1 - self.b2**self.t)
        return self.lr * mh / (np.sqrt(vh) + 1e-8)


def centred_ranks(x):
    r = np.empty(x.size)
    r[np.argsort(x)] = np.arange(x.size)
    return r / (x.size - 1) - 0.5


def train(iterations, pairs, steps, sigma=0.05, lr=0.03, weight_decay=0.005, seed=1):
    rng = np.random.default_rng(seed)
    theta = np.zeros(OBS * ACT + ACT)
    opt = Adam(theta.size, lr)
    env = make_env(2 * pairs, seed=100, steps=steps)
    history = []
    for it in range(iterations):
        eps = rng.standard_normal((pairs, theta.size))
        population = np.concatenate([theta + sigma * eps, theta - sigma * eps])
        # Every iteration flies new episodes (the env's next episodes, not a fixed set).
        returns, _ = episode_returns(env, population)
        ranks = centred_ranks(returns)
        grad = (ranks[:pairs] - ranks[pairs:]) @ eps / (2 * pairs * sigma)
        theta += opt.ascent(grad - weight_decay * theta)
        history.append(float(np.mean(returns)))
        if (it + 1) % 10 == 0 or it == 0:
            print(f"iteration {it + 1}: mean return of the population {history[-1]:.3f}", flush=True)
    return theta, history


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a short run (the test's): 40 iterations, 10 s episodes")
    ap.add_argument("--iterations", type=int, default=None)
    ap.add_argument("--json", help="write the figures to this JSON file")
    args = ap.parse_args(argv)
    iterations = args.iterations or (40 if args.quick else 150)
    pairs = 24 if args.quick else 48
    steps = 1000 if args.quick else 1500  # training episodes: 10 s or 15 s at 100 Hz
    start = time.perf_counter()
    theta, history = train(iterations, pairs, steps)
    # Evaluation: 64 episodes of 30 s from another seed, the same for both policies.
    evaluation = make_env(64, seed=7, steps=3000)
    zero = np.zeros((64, theta.size))
    learnt = np.tile(theta, (64, 1))
    r0, w0 = episode_returns(evaluation, zero, seed=7)
    r1, w1 = episode_returns(evaluation, learnt, seed=7)
    result = {
        "iterations": iterations, "pairs": pairs, "training_episode_s": steps * 0.01,
        "return_initial": float(np.mean(r0)), "return_learnt": float(np.mean(r1)),
        "hold_error_initial_m": float(np.median(w0)), "hold_error_learnt_m_median": float(np.median(w1)),
        "hold_error_learnt_m_max": float(np.max(w1)), "history": history,
        "wall_time_s": time.perf_counter() - start,
    }
    print(f"mean return over 64 episodes of 30 s: initial policy {result['return_initial']:.2f}, "
          f"learnt {result['return_learnt']:.2f}")
    print(f"distance from the pose over the last 10 s: learnt median "
          f"{result['hold_error_learnt_m_median']:.3f} m, max {result['hold_error_learnt_m_max']:.3f} m "
          f"(initial policy: median {result['hold_error_initial_m']:.2f} m)")
    print(f"wall time {result['wall_time_s']:.1f} s")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)
    return result


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
