"""Tuning the PID-P cascade by the cross-entropy method over rovbench.VecEnv (docs/learning.md).

Each env of a VecEnv flies one candidate gain set on the book's task (rest at the origin to
x_d = y_d = 2 m); a second VecEnv flies the same candidates in a 0.2 m/s current towards north.
The PID-P law (include/rovbench/control/controllers.h), here in numpy for all candidates at once:

    e = eta_d - eta (angles wrapped),   eta_dot_c = Kp e + Ki int(e)   (outer PID, Kd = 0),
    nu_c = J(eta)^-1 eta_dot_c,         tau = Kv (nu_c - nu)           (inner P),

with conditional integration (the integral holds while an action entry is clipped) and
|Ki int(e)| <= 0.5, as the C++ controller. The action is tau in the env's normalised units
(tau / wrench_scale, clipped to [-1, 1] by the env). Tuned: Kp and Ki for four groups of degrees of
freedom (x-y, z, roll-pitch, yaw) and the scale s of the inner gain Kv = s diag(M); the defaults
are PidPGains::Tuned's (Kv = diag(M), Kp = 0.5, Ki = Kp^2 / 8).

Cost of a candidate (lower is better), summed over still water and the current:
    position IAE  int (|e_x| + |e_y| + |e_z|) dt  [m s]  +  0.01 int |a|^2 dt  (effort),
with 1000 added for an episode that terminates (tilt or distance).

    PYTHONPATH=build/release/python /usr/bin/python3 examples/learning/cem_pid_tuning.py [--quick] [--json out.json]
"""

import argparse
import json
import sys
import time

import numpy as np

import rovbench as rb

GROUPS = ("xy", "z", "roll-pitch", "yaw")
GROUP_OF_DOF = np.array([0, 0, 1, 2, 2, 3])  # x y z phi theta psi -> group
TERMINATION_COST = 1000.0
EFFORT_WEIGHT = 0.01


def default_parameters():
    """log([kp (4 groups), ki (4 groups), inner scale]) of PidPGains::Tuned."""
    kp = np.full(4, 0.5)
    return np.log(np.concatenate([kp, kp**2 / 8.0, [1.0]]))


def wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def pid_p_actions(params, obs, integral, target, inner_diag, scale, dt):
    """Normalised wrench actions of every candidate (rows of params: log gains) for states obs
    (N x 12); updates integral (N x 6) in place."""
    g = np.exp(params)
    kp = g[:, :4][:, GROUP_OF_DOF]
    ki = g[:, 4:8][:, GROUP_OF_DOF]
    kv = g[:, 8:9] * inner_diag
    eta, nu = obs[:, :6], obs[:, 6:]
    e = target - eta
    e[:, 3:] = wrap(e[:, 3:])
    eta_dot_c = kp * e + ki * integral
    phi, theta, psi = eta[:, 3], eta[:, 4], eta[:, 5]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    # nu_c = J^-1 eta_dot_c: R^T v for the linear part, T^-1 for the Euler rates (Eq. 1.25).
    vx, vy, vz = eta_dot_c[:, 0], eta_dot_c[:, 1], eta_dot_c[:, 2]
    r00, r01, r02 = cp * ct, sp * ct, -st
    r10, r11, r12 = cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf
    r20, r21, r22 = cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf
    dphi, dtheta, dpsi = eta_dot_c[:, 3], eta_dot_c[:, 4], eta_dot_c[:, 5]
    nu_c = np.stack([r00 * vx + r01 * vy + r02 * vz, r10 * vx + r11 * vy + r12 * vz, r20 * vx + r21 * vy + r22 * vz,
                     dphi - st * dpsi, cf * dtheta + ct * sf * dpsi, -sf * dtheta + ct * cf * dpsi], axis=1)
    a = kv * (nu_c - nu) / scale
    # Conditional integration and the clamp on the integral term, as PidPController.
    hold = np.any(np.abs(a) > 1.0, axis=1)
    integral[~hold] += dt * e[~hold]
    bound = 0.5 / ki
    np.clip(integral, -bound, bound, out=integral)
    return a


def evaluate(params, steps, seed=0):
    """Cost of each candidate (rows of params) over `steps` steps, still water plus 0.2 m/s current;
    returns (total, per-condition dict of arrays)."""
    n = params.shape[0]
    inner_diag = np.diag(rb.Vehicle.benchmark().mass_matrix())
    parts = {}
    for name, current in (("still", [0.0, 0.0, 0.0]), ("current", [0.2, 0.0, 0.0])):
        env = rb.VecEnv(n, task="setpoint", seed=seed, current_ned_m_s=current, max_episode_steps=steps)
        obs, _ = env.reset()
        target = env.targets()
        integral = np.zeros((n, 6))
        iae = np.zeros(n)
        effort = np.zeros(n)
        alive = np.ones(n, dtype=bool)
        dt = env.dt
        for _ in range(steps):
            a = pid_p_actions(params, obs, integral, target, inner_diag, env.wrench_scale, dt)
            a = np.clip(a, -1.0, 1.0)
            obs, _, terminated, truncated, info = env.step(a)
            final = obs
            if info:
                final = obs.copy()
                ended = info["_final_observation"]
                final[ended] = np.stack(info["final_observation"][ended])
            iae += alive * dt * np.abs(target[:, :3] - final[:, :3]).sum(axis=1)
            effort += alive * dt * (a**2).sum(axis=1)
            dead = alive & terminated
            iae[dead] += TERMINATION_COST
            alive &= ~terminated
        parts[name] = {"iae": iae, "effort": effort, "cost": iae + EFFORT_WEIGHT * effort}
    return parts["still"]["cost"] + parts["current"]["cost"], parts


def cem(iterations, population, steps, elite_fraction=0.2, seed=1):
    """Cross-entropy method on the log gains: sample a Gaussian, keep the elite, refit; the best
    candidate so far (the default gains at first) is always in the population."""
    rng = np.random.default_rng(seed)
    mean = default_parameters()
    std = np.full(mean.size, 0.5)
    best = mean.copy()
    best_cost, _ = evaluate(best[None, :], steps)
    best_cost = float(best_cost[0])
    history = [best_cost]
    n_elite = max(2, int(round(elite_fraction * population)))
    for it in range(iterations):
        pop = mean + std * rng.standard_normal((population, mean.size))
        pop[0] = best
        cost, _ = evaluate(pop, steps)
        order = np.argsort(cost)
        elite = pop[order[:n_elite]]
        mean = elite.mean(axis=0)
        std = np.maximum(elite.std(axis=0), 0.05)
        if cost[order[0]] < best_cost:
            best, best_cost = pop[order[0]].copy(), float(cost[order[0]])
        history.append(best_cost)
        print(f"iteration {it + 1}: best cost {best_cost:.3f}, population median {np.median(cost):.3f}", flush=True)
    return best, history


def describe(params):
    g = np.exp(params)
    return {**{f"kp_{k}": float(g[i]) for i, k in enumerate(GROUPS)},
            **{f"ki_{k}": float(g[4 + i]) for i, k in enumerate(GROUPS)}, "inner_scale": float(g[8])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a short run (the test's): 3 iterations, 30 s episodes")
    ap.add_argument("--iterations", type=int, default=None)
    ap.add_argument("--population", type=int, default=None)
    ap.add_argument("--json", help="write the figures to this JSON file")
    args = ap.parse_args(argv)
    iterations = args.iterations or (3 if args.quick else 10)
    population = args.population or (24 if args.quick else 64)
    steps = 3000 if args.quick else 6000  # 30 s or 60 s at 100 Hz
    start = time.perf_counter()
    best, history = cem(iterations, population, steps)
    both = np.stack([default_parameters(), best])
    _, parts = evaluate(both, steps)
    result = {
        "iterations": iterations, "population": population, "episode_s": steps * 0.01,
        "default": describe(default_parameters()), "tuned": describe(best),
        "cost": {name: {"default": float(parts[name]["cost"][0]), "tuned": float(parts[name]["cost"][1])}
                 for name in parts},
        "position_iae_m_s": {name: {"default": float(parts[name]["iae"][0]), "tuned": float(parts[name]["iae"][1])}
                             for name in parts},
        "history": history, "wall_time_s": time.perf_counter() - start,
    }
    print(f"{'':10} {'cost default':>13} {'cost tuned':>11} {'IAE default':>12} {'IAE tuned':>10}")
    for name in parts:
        c, i = result["cost"][name], result["position_iae_m_s"][name]
        print(f"{name:10} {c['default']:13.3f} {c['tuned']:11.3f} {i['default']:12.3f} {i['tuned']:10.3f}")
    print("tuned gains:", ", ".join(f"{k} {v:.4g}" for k, v in result["tuned"].items()))
    print(f"wall time {result['wall_time_s']:.1f} s")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)
    return result


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
