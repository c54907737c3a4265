"""Closed-loop runs from Python against `rovbench control` and `rovbench compare`."""

import json
import math

import numpy as np
import pytest

import rovbench as rb


def metrics_from_compare(cli, tmp_path, *args):
    path = tmp_path / "compare.json"
    cli("compare", "--format", "json", "--out", path, "--quiet", *args)
    (run,) = json.loads(path.read_text())["runs"]
    assert run["ok"], run
    return run


def assert_metrics_equal(py, ref):
    # nlohmann::json prints the shortest decimal that reads back to the same double, so the JSON
    # holds the CLI's doubles exactly; both sides ran the same library code: tolerance zero.
    for key in ("position_error_2norm", "position_iae", "position_error_final", "effort_abs", "effort_sq",
                "time_saturated_s", "max_abs_roll", "max_abs_pitch"):
        assert py[key] == ref[key], key
    for dof, ref_dof in ref["dof"].items():
        for key, value in ref_dof.items():
            got = py["dof"][dof][key]
            if value is None:  # JSON null: a settling time that never came
                assert math.isinf(got), (dof, key)
            else:
                assert got == value, (dof, key)


def test_book_task_matches_rovbench_control(cli, tmp_path):
    # The book's task (x_d = y_d = 2 m from rest, 300 s, 100 Hz, pseudoinverse allocation).
    r = rb.run_closed_loop(controller="pid-p")
    n = 30001
    assert r["t"].shape == (n,) and r["states"].shape == (n, 12) and r["commands"].shape == (n, 6)
    assert r["reference"].shape == (n, 6) and r["tau_demand"].shape == (n, 6)
    np.testing.assert_array_equal(r["reference"][-1], [2, 2, 0, 0, 0, 0])
    assert_metrics_equal(r["metrics"], metrics_from_compare(cli, tmp_path, "--controllers", "pid-p"))
    # The log that `rovbench control --out` writes (17 digits, so exact) is the same run.
    csv = tmp_path / "run.csv"
    text = cli("control", "--controller", "pid-p", "--out", csv).stdout
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 1:13], r["states"])
    np.testing.assert_array_equal(data[:, 19:25], r["reference"])
    # And the printed table (4 significant digits) says the same.
    x_row = next(line.split() for line in text.splitlines() if line.startswith("x "))
    assert float(x_row[1]) == pytest.approx(r["metrics"]["dof"]["x"]["iae"], rel=5e-4)


def test_scenario_file_and_overrides_match_the_cli(cli, tmp_path, repo):
    scenario = repo / "examples" / "control" / "current_0p2.yaml"
    args = ["--scenario", scenario, "--duration", "120", "--allocation", "constrained"]
    ref = metrics_from_compare(cli, tmp_path, *args, "--controllers", "pd-stiff")
    r = rb.run_closed_loop(controller="pd-stiff", scenario=scenario, duration_s=120, allocation="constrained")
    assert r["label"] == "pd-stiff"
    assert_metrics_equal(r["metrics"], ref)
    # A 0.2 m/s current pushes PD with gravity compensation off the target (no integral action).
    assert r["metrics"]["position_error_final"] > 0.01


def test_gains_presets_and_errors():
    assert rb.controller_types()[:4] == ["pid-p", "pd-gravity", "backstepping", "backstepping-book"]
    assert rb.controller_presets("pid-p")[:2] == ["tuned", "book"]
    assert any(g.startswith("kp ") for g in rb.controller_gain_names("pd-gravity"))
    base = rb.run_closed_loop(controller="pd-gravity", duration_s=60)
    stiff = rb.run_closed_loop(controller="pd-gravity", duration_s=60, gains={"kp": 5.0})
    # A stiffer spring reaches the set-point sooner: the gain did reach the controller.
    assert stiff["metrics"]["dof"]["x"]["iae"] < 0.8 * base["metrics"]["dof"]["x"]["iae"]
    with pytest.raises(rb.InputError, match=r"unknown controller 'pid' \(known: pid-p, "):
        rb.run_closed_loop(controller="pid")
    with pytest.raises(rb.InputError, match=r"kq"):
        rb.run_closed_loop(controller="pd-gravity", gains={"kq": 1.0})
    with pytest.raises(rb.InputError, match=r"target: unknown pose entry 'u'"):
        rb.run_closed_loop(target={"u": 1.0})


def test_metrics_function_recomputes_a_run():
    r = rb.run_closed_loop(controller="backstepping", target={"x": 1, "z": 0.5}, duration_s=100)
    m = rb.closed_loop_metrics(r["t"], r["states"], r["commands"], r["reference"], r["control_period_s"],
                               r["saturated_samples"])
    assert m == r["metrics"]  # the same computation on the same log
    assert r["metrics"]["dof"]["z"]["has_step"] and not r["metrics"]["dof"]["y"]["has_step"]


def test_waypoints_and_decoupled():
    wp = rb.run_closed_loop(controller="backstepping", duration_s=150,
                            waypoints=[{"pose": {"x": 1}, "hold_s": 5}, {"pose": {"x": 1, "y": 1}}])
    # The reference follows the schedule to the last corner and holds it.
    np.testing.assert_allclose(wp["reference"][-1], [1, 1, 0, 0, 0, 0], atol=1e-12)
    dec = rb.run_closed_loop(controller="backstepping", target={"x": 2, "y": 2, "z": 1}, decoupled=True,
                             duration_s=200)
    ref = dec["reference"]
    # Fig. 1.3: the depth changes only once the horizontal position has arrived, never both at once.
    diving = ref[:, 2] > 0
    assert diving.any() and (ref[:, 0] < 2).any()
    np.testing.assert_array_equal(ref[diving, :2], 2.0)


def test_runs_in_threads_equal_serial_runs():
    # Each call builds its own model, controller and allocator, and releases the GIL while it runs:
    # runs in a thread pool (or Dask's threaded scheduler) must give the serial results, bit for bit.
    from concurrent.futures import ThreadPoolExecutor

    jobs = [dict(controller=c, duration_s=60) for c in ("pid-p", "pd-gravity", "backstepping", "mpc")]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(lambda kw: rb.run_closed_loop(**kw), jobs))
    for kw, got in zip(jobs, parallel):
        np.testing.assert_array_equal(got["states"], rb.run_closed_loop(**kw)["states"])


def test_harder_plant_from_files(repo, tmp_path):
    # Thruster lags from the vehicle file: one state per thruster, and each thruster's thrust.
    lag = rb.run_closed_loop(vehicle=str(repo / "vehicles" / "chin2020_thruster_dynamics.yaml"), duration_s=5.0)
    assert lag["extension_names"] == [f"thrust{i}_N" for i in range(1, 7)]
    assert lag["extension"].shape == (501, 6)
    assert lag["thrust"].shape == (501, 6)
    # The thrust lags the command: after the first sample it is not yet f_T u (a 0.2 s lag).
    assert not np.allclose(lag["thrust"][1], lag["commands"][1])
    # A fault from the scenario file: T5 gives nothing from 20 s, and the events say so.
    fault = rb.run_closed_loop(scenario=str(repo / "scenarios" / "thruster5_lost.yaml"), duration_s=25.0)
    t = fault["t"]
    assert np.all(fault["thrust"][t >= 20.0 - 1e-9, 4] == 0.0)
    assert fault["events"][0] == "t = 20 s: thruster 5 lost"
    assert "rank 5" in fault["events"][1]
    # Control from the sensors through the EKF.
    scen = tmp_path / "ekf.yaml"
    scen.write_text("observation: sensors+ekf\n")
    ekf = rb.run_closed_loop(scenario=str(scen), duration_s=10.0)
    assert ekf["observation"] == "sensors+ekf"
    assert ekf["estimate"].shape == (1001, 12)
    assert ekf["nees"].shape == (1001,)
    # The estimate tracks the truth to centimetres in 10 s of dead reckoning.
    assert np.max(np.abs(ekf["estimate"][:, :3] - ekf["states"][:, :3])) < 0.05
    # The book's plant: no thrust log, no extension, no estimate.
    book = rb.run_closed_loop(duration_s=1.0)
    assert book["thrust"].shape == (101, 0) and book["estimate"].shape == (101, 0) and book["events"] == []
