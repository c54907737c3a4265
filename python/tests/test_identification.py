"""Identification from Python: the book's experiments simulated on the benchmark and fitted back."""

import numpy as np
import pytest

import rovbench as rb

BENCH = rb.Vehicle.benchmark()


def test_least_squares_exact_data_and_rank_deficiency():
    rng = np.random.default_rng(7)
    H = rng.normal(size=(50, 3))
    theta = np.array([1.5, -2.0, 0.25])
    fit = rb.least_squares(H, H @ theta)
    np.testing.assert_allclose(fit["theta"], theta, rtol=1e-12)  # exact data: rounding only
    assert fit["covariance"].shape == (3, 3) and fit["residuals"].shape == (50,) and fit["r_squared"] == 1.0
    H[:, 2] = 2 * H[:, 0]
    with pytest.raises(rb.InputError, match=r"rank"):
        rb.least_squares(H, H @ theta)


def test_heave_step_recovers_the_benchmark():
    e = rb.heave_step_experiment()
    # The book's test: 10 N from T3 = T4 = 5 V to 1 m depth (docs/identification.md: 8.07 s).
    assert e["t"].shape == e["channels"]["w"].shape and e["commands"].shape == (e["t"].size, 6)
    assert e["units"]["w"] == "m_s" and e["units"]["az"] == "m_s2"
    assert e["t"][-1] == pytest.approx(8.07, abs=0.01)
    thrust = e["commands"][:, 2] + e["commands"][:, 3]  # f_T = 1 N/V
    est = rb.identify_heave(e["channels"]["w"], e["channels"]["az"], thrust, mass_kg=75.0, quadratic=True)
    # Noise-free data and the heave model with its quadratic term: the truth up to the small pitch the
    # T3 + T4 pattern also excites (Eq. 3.8: -0.071 N m per V), which couples into heave at ~1e-6.
    assert est["added_mass"] == pytest.approx(BENCH.added_mass[2, 2], rel=1e-5)
    assert est["linear_damping"] == pytest.approx(BENCH.linear_damping[2, 2], rel=1e-5)
    assert est["quadratic_damping"] == pytest.approx(BENCH.quadratic_damping[2, 2], rel=1e-5)
    # The book's linear-only regression (Table 3.9's "-") cannot: the quadratic drag goes elsewhere.
    linear = rb.identify_heave(e["channels"]["w"], e["channels"]["az"], thrust)
    assert np.isnan(linear["quadratic_damping"])
    assert abs(linear["added_mass"] - 126.144) > 10
    rls = rb.identify_heave(e["channels"]["w"], e["channels"]["az"], thrust, quadratic=True, rls_lambda=0.99)
    assert np.isnan(rls["added_mass_sd"]) and np.isfinite(rls["added_mass"])


def test_free_decay_fit_recovers_heave_damping():
    e = rb.free_decay_experiment(dof=2, initial_velocity=0.3, duration_s=30)
    # No spring in heave (k = 0): the decay fixes only D / (m + m_a), so the added mass is held known.
    fit = rb.fit_free_decay(e["t"], e["channels"]["z"], inertia=75.0, stiffness=0.0, added_mass=126.144)
    assert fit["linear_damping"] == pytest.approx(5.682, rel=1e-6)  # noise-free: the fit's tolerance
    assert fit["quadratic_damping"] == pytest.approx(273.8, rel=1e-6)
    assert fit["predicted"].shape == e["t"].shape


def test_drag_and_yaw_fits():
    v = np.linspace(0.2, 1.0, 5)
    fit = rb.fit_drag(v, 105.29 * v**2 + 3.221 * v)  # Fig. 3.9's surge law, exact data
    assert fit["quadratic"] == pytest.approx(105.29, rel=1e-10)
    assert fit["linear"] == pytest.approx(3.221, rel=1e-10)
    runs = rb.yaw_constant_experiment(commands_V=[1.3, 2.0, 2.7])
    volts = np.array([1.3, 2.0, 2.7])
    n_per_volt = BENCH.thruster_matrix[5] @ np.array([-1, 1, 0, 0, -1, 1.0])  # Eq. 3.8: 1.492 N m per V
    rate = np.array([run["channels"]["r"][-1] for run in runs])
    yaw = rb.fit_yaw_steady_state(rate, n_per_volt * volts)
    # The benchmark's N_|r|r = 6.079, no linear yaw damping; a steady run keeps a 1e-5 ripple (roll).
    assert yaw["quadratic"] == pytest.approx(6.079, rel=1e-4)
    assert abs(yaw["linear"]) < 1e-3
    with pytest.raises(rb.InputError):
        rb.fit_drag([0.5], [1.0])
