#!/usr/bin/python3
"""The effect of each harder-plant option on the book's task, as figures and a table.

Runs `rovbench control` (PID-P, the book's task x_d = y_d = 2 m from rest) once on the book's plant
and once with each option of docs/thrusters.md, docs/environment.md, docs/tether.md and
docs/navigation.md, then writes one PNG per effect and `plant_effects.md`, the table of measured
figures the docs quote. Nothing here is typed in: every number comes from the runs.

Usage: plant_effects.py ROVBENCH_CLI OUT_DIR [--duration S]
  ROVBENCH_CLI  the built command line (build/release/rovbench)
  OUT_DIR       where the PNGs and plant_effects.md go (docs/figures for the committed ones)
  --duration S  simulated seconds per run (default 300, the book's; the CTest uses less)
"""
import argparse
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def scenario_text(name, duration, edit=None):
    """A scenario file of the repository with its duration replaced and lines optionally edited."""
    with open(os.path.join(ROOT, "scenarios", name), encoding="utf-8") as f:
        lines = [ln for ln in f.read().splitlines() if not ln.startswith("duration_s:")]
    text = "\n".join(lines) + "\n"
    if edit:
        text = edit(text)
    return f"duration_s: {duration}\n" + text


def run(cli, tmp, label, text, vehicle=None):
    """Runs PID-P on a scenario text; returns the result columns by name."""
    scen = os.path.join(tmp, label + ".yaml")
    out = os.path.join(tmp, label + ".csv")
    with open(scen, "w", encoding="utf-8") as f:
        f.write(text)
    cmd = [cli, "control", "--scenario", scen, "--controller", "pid-p", "--out", out, "--quiet"]
    if vehicle:
        cmd += ["--vehicle", os.path.join(ROOT, vehicle)]
    subprocess.run(cmd, check=True)
    data = np.genfromtxt(out, delimiter=",", names=True)
    return {name: data[name] for name in data.dtype.names}


def figures_of(r, t_fault=None):
    """The figures the table reports for one run."""
    t = r["t"]
    dt = t[1] - t[0]
    err = np.hypot(r["x"] - r["x_d"], r["y"] - r["y_d"])
    out = {
        "final position error [m]": err[-1],
        "max abs roll [rad]": np.max(np.abs(r["phi"])),
        "max abs pitch [rad]": np.max(np.abs(r["theta"])),
        "integrated position error [m s]": np.sum(err) * dt,
    }
    if t_fault is not None:
        out[f"position error integrated after {t_fault:g} s [m s]"] = np.sum(err[t >= t_fault]) * dt
        out[f"peak position error after {t_fault:g} s [m]"] = np.max(err[t >= t_fault])
        out["T5 command at the end [V]"] = r["u5"][-1]
    return out


def plot_xy(path, title, runs):
    """x and y against time for each (label, result)."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    for label, r in runs:
        axes[0].plot(r["t"], r["x"], label=label)
        axes[1].plot(r["t"], r["y"], label=label)
        axes[2].plot(r["t"], r["psi"], label=label)
    for ax, name in zip(axes, ["x [m]", "y [m]", "psi [rad]"]):
        ax.set_xlabel("t [s]")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cli")
    ap.add_argument("out")
    ap.add_argument("--duration", type=float, default=300.0)
    args = ap.parse_args()
    if args.duration <= 30.0:
        sys.exit("plant_effects.py: --duration must exceed 30 s (the fault acts at 20 s)")
    os.makedirs(args.out, exist_ok=True)
    d = args.duration
    rows = []  # (effect, run, figures)
    with tempfile.TemporaryDirectory() as tmp:
        book = scenario_text("current_disturbance.yaml", d, lambda s: s.split("controllers:")[0])
        still = run(args.cli, tmp, "book", book.replace("current_ned_m_s: [0.1414, 0.1414, 0]\n", ""))
        current = run(args.cli, tmp, "current", book)

        # 1. Thruster dynamics: the benchmark with lagging, dead-zoned, asymmetric thrusters.
        lag = run(args.cli, tmp, "lag", book.replace("current_ned_m_s: [0.1414, 0.1414, 0]\n", ""),
                  vehicle="vehicles/chin2020_thruster_dynamics.yaml")
        plot_xy(os.path.join(args.out, "plant_thrusters.png"),
                "Thruster dynamics: ideal (the book) vs first-order 0.2 s, 0.5 V dead zone, reverse 0.8",
                [("ideal", still), ("thruster dynamics", lag)])
        rows += [("thrusters", "ideal (book)", figures_of(still)), ("thrusters", "first-order + dead zone", figures_of(lag))]

        # 2. Thruster 5 lost at 20 s in the 0.2 m/s current, with and without fault awareness.
        aware = run(args.cli, tmp, "aware", scenario_text("thruster5_lost.yaml", d))
        blind = run(args.cli, tmp, "blind", scenario_text(
            "thruster5_lost.yaml", d,
            lambda s: s.replace("fault_aware: true, detection_delay_s: 0.5", "fault_aware: false")))
        plot_xy(os.path.join(args.out, "plant_fault.png"),
                "Thruster 5 lost at 20 s in a 0.2 m/s current: fault-aware allocation vs not",
                [("no fault", current), ("T5 lost, fault-aware", aware), ("T5 lost, not aware", blind)])
        rows += [("fault", "no fault", figures_of(current, 20.0)),
                 ("fault", "T5 lost, fault-aware", figures_of(aware, 20.0)),
                 ("fault", "T5 lost, not aware", figures_of(blind, 20.0))]

        # 3. A Gauss-Markov current about the same mean, weaker with depth.
        gm = run(args.cli, tmp, "gm", scenario_text("gauss_markov_current.yaml", d))
        plot_xy(os.path.join(args.out, "plant_current.png"),
                "Current: constant 0.2 m/s north-east vs Gauss-Markov about it",
                [("constant", current), ("Gauss-Markov", gm)])
        rows += [("current", "constant 0.2 m/s", figures_of(current)), ("current", "Gauss-Markov", figures_of(gm))]

        # 4. The tether from a TMS 15 m behind and 10 m above, in the same current.
        teth = run(args.cli, tmp, "tether", scenario_text("tether.yaml", d))
        plot_xy(os.path.join(args.out, "plant_tether.png"),
                "Tether: none vs a 30 m umbilical to a TMS, 0.2 m/s current",
                [("no tether", current), ("tether", teth)])
        rows += [("tether", "no tether", figures_of(current)), ("tether", "30 m tether", figures_of(teth))]

        # 5. Control from sensors through the EKF, in still water.
        ekf = run(args.cli, tmp, "ekf",
                  book.replace("current_ned_m_s: [0.1414, 0.1414, 0]\n", "observation: sensors+ekf\n"))
        plot_xy(os.path.join(args.out, "plant_navigation.png"),
                "Observation: true state vs DVL + IMU + depth through the EKF (dead-reckoned x, y)",
                [("true state", still), ("sensors + EKF", ekf)])
        rows += [("navigation", "true state", figures_of(still)), ("navigation", "sensors + EKF", figures_of(ekf))]

    keys = []
    for _, _, f in rows:
        keys += [k for k in f if k not in keys]
    with open(os.path.join(args.out, "plant_effects.md"), "w", encoding="utf-8") as f:
        f.write(f"# The harder plant on the book's task (PID-P, {d:g} s)\n\n")
        f.write("Written by `scripts/plant_effects.py`; figures `plant_*.png` beside this file.\n\n")
        f.write("| effect | run | " + " | ".join(keys) + " |\n")
        f.write("|---|---|" + "---|" * len(keys) + "\n")
        for effect, label, fig in rows:
            cells = [f"{fig[k]:.4g}" if k in fig else "" for k in keys]
            f.write(f"| {effect} | {label} | " + " | ".join(cells) + " |\n")
    print(f"plant_effects.py: {len(rows)} runs, figures and plant_effects.md in {args.out}")


if __name__ == "__main__":
    main()
