#!/usr/bin/env python3
"""Figs. 2.24 and 2.25 of Chin & Lau (2020) from Python: the open-loop run of Sect. 2.7.

The book's Simulink model runs the benchmark ROV with the heave thrusters T3 = T4 = 2 V (ode45,
relative tolerance 1e-3), saves the body velocities as `bout` and the positions as `eout`, and
plots each in 2x3 panels. This script does the same through the `rovbench` module, then adds what
Sect. 4.1 says about the run: the linear model of Eq. 4.2 settles at a heave speed of 0.704 m/s
where the nonlinear one settles at 0.1109 m/s (4 N = 5.682 w + 273.8 w^2).

Cells are separated by `# %%` (run them one by one in an editor that knows the marker, or the
whole file). Usage, after `make demo`:

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/book_figure.py [OUTDIR]

writes OUTDIR/fig2_24_velocity.png, OUTDIR/fig2_25_position.png, OUTDIR/fig4_2_linear_vs_nonlinear.png
(with python3-matplotlib) and OUTDIR/sect2_7_heave.mat (t, eout, bout, u for the book's MATLAB
plotting script) into OUTDIR (default results/). Runs in about a second plus matplotlib's import.
"""

# %% Set-up
import pathlib
import sys

import numpy as np

try:
    import rovbench as rb
except ImportError as e:  # the module is built by `make demo` into build/release/python
    sys.exit(f"cannot import rovbench ({e}); run with PYTHONPATH=build/release/python")

out_dir = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results")
out_dir.mkdir(parents=True, exist_ok=True)

# %% The run of Sect. 2.7: T3 = T4 = 2 V for 300 s on the benchmark ROV, results every 0.1 s
vehicle = rb.Vehicle.benchmark()
voltages = [0, 0, 2, 2, 0, 0]
run = rb.simulate(vehicle=vehicle, voltages=voltages, duration_s=300, sample_time_s=0.1)
t = run["t"]
eout = run["states"][:, :6]  # x y z [m], phi theta psi [rad]: the book's eout
bout = run["states"][:, 6:]  # u v w [m/s], p q r [rad/s]: the book's bout
print(f"nonlinear model: {run['steps']} solver steps, {run['wall_time_s'] * 1e3:.1f} ms")
print(f"  at t = {t[-1]:g} s: z = {eout[-1, 2]:.3f} m, w = {bout[-1, 2]:.4f} m/s (steady heave 0.1109 m/s)")

# The same numbers for MATLAB: `load sect2_7_heave.mat` and the book's plotting script runs unchanged.
rb.write_result(run, out_dir / "sect2_7_heave.mat")

# %% Sect. 4.1: the linear model of Eq. 4.2 under the same input
# x_dot = A x + B u with the book's frozen coefficients at u_o = 0.001, w_o = 0.05 m/s, psi_o = 90 deg;
# the book uses it in absolute form from rest (docs/analysis.md).
linear = rb.book_linear_model(vehicle, u_o=0.001, w_o=0.05, psi_o=np.pi / 2)
nu_linear = linear.response(t, voltages)  # exact (matrix exponential), N x 6
print(f"linear model (Eq. 4.2): w = {nu_linear[-1, 2]:.3f} m/s at t = {t[-1]:g} s (Sect. 4.1: about 0.6 m/s above)")

# %% Figs. 2.24 and 2.25: 2x3 panels, as the book's `subplot(2,3,k); plot(t, bout(:,k))`
try:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display needed
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("python3-matplotlib is not installed: no PNG written")

if plt is not None:
    panels = {
        "fig2_24_velocity.png": ("Velocity response", bout, ["u (m/s)", "v (m/s)", "w (m/s)", "p (rad/s)",
                                                             "q (rad/s)", "r (rad/s)"]),
        "fig2_25_position.png": ("Position response", eout, ["x (m)", "y (m)", "z (m)", r"$\phi$ (rad)",
                                                             r"$\theta$ (rad)", r"$\psi$ (rad)"]),
    }
    for name, (title, data, labels) in panels.items():
        fig, axes = plt.subplots(2, 3, figsize=(11, 6), constrained_layout=True)
        for k, ax in enumerate(axes.flat):
            ax.plot(t, data[:, k])
            ax.set_xlabel("Time (sec)")
            ax.set_ylabel(labels[k])
            ax.grid(True, alpha=0.3)
        fig.suptitle(f"{title}: T3 = T4 = 2 V (Sect. 2.7)")
        fig.savefig(out_dir / name, dpi=100)
        plt.close(fig)
        print(f"wrote {out_dir / name}")

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.plot(t, bout[:, 2], label="nonlinear model")
    ax.plot(t, nu_linear[:, 2], "--", label="linear model, Eq. 4.2")
    ax.set_xlabel("Time (sec)")
    ax.set_ylabel("w (m/s)")
    ax.set_title("Heave velocity, T3 = T4 = 2 V (Sect. 4.1)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.savefig(out_dir / "fig4_2_linear_vs_nonlinear.png", dpi=100)
    plt.close(fig)
    print(f"wrote {out_dir / 'fig4_2_linear_vs_nonlinear.png'}")
