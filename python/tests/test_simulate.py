"""Open-loop runs from Python against the command-line binary, and the GIL release."""

import threading
import time

import numpy as np
import pytest

import rovbench as rb


def read_csv(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0], data[:, 1:13], data[:, 13:]


def test_sect_2_7_run_matches_the_cli(cli, tmp_path):
    # The book's Sect. 2.7 run: T3 = T4 = 2 V for 300 s, rows every 0.1 s, ode45 settings.
    csv = tmp_path / "heave.csv"
    cli("simulate", "--voltages", "0,0,2,2,0,0", "--duration", "300", "--out", csv, "--quiet")
    t, states, commands = read_csv(csv)
    r = rb.simulate(voltages=[0, 0, 2, 2, 0, 0], duration_s=300)
    assert r["t"].shape == (3001,) and r["states"].shape == (3001, 12) and r["commands"].shape == (3001, 6)
    # Tolerance zero: both call the same Simulate of librovbench_core with the same inputs, and the
    # CSV's 17 significant digits read back to the identical doubles.
    np.testing.assert_array_equal(r["t"], t)
    np.testing.assert_array_equal(r["states"], states)
    np.testing.assert_array_equal(r["commands"], commands)
    # And it is the book's run: heave settles at 4 N = 5.682 w + 273.8 w^2, w = 0.1109 m/s (docs/model.md).
    assert r["states"][-1, 8] == pytest.approx(0.1109, abs=5e-5)


def test_options_reach_the_solver(tmp_path, cli):
    x0 = [0, 0, 0, 0.3, 0, 0, 0, 0, 0, 0, 0, 0]
    csv = tmp_path / "tilt.csv"
    cli("simulate", "--solver", "rk4", "--step", "0.005", "--initial", ",".join(map(str, x0)),
        "--voltages", "0,0,0,0,0,0", "--duration", "5", "--sample-time", "0.05", "--out", csv, "--quiet")
    _, states, _ = read_csv(csv)
    r = rb.simulate(solver="rk4", step_s=0.005, initial_state=x0, voltages=np.zeros(6), duration_s=5,
                    sample_time_s=0.05)
    np.testing.assert_array_equal(r["states"], states)  # same code path, exact
    # RK4 takes fixed steps: 5 s / 0.005 s = 1000 (shortened only to land on samples, which these are).
    assert r["steps"] == 1000


def test_schedule_and_scenario_file(repo):
    # A step schedule equals the scenario file that describes it.
    r1 = rb.simulate(input_times=[0, 100], input_commands=[[0, 0, 2, 2, 0, 0], [0, 0, 0, 0, 0, 0]], duration_s=200)
    u = r1["commands"]
    assert u[999, 2] == 2.0 and u[1000, 2] == 0.0  # right-continuous: the new row holds from t = 100 s
    r2 = rb.simulate(scenario=repo / "examples" / "scenarios" / "book_sect2_7_heave.yaml", duration_s=30)
    r3 = rb.simulate(voltages=[0, 0, 2, 2, 0, 0], duration_s=30)
    np.testing.assert_array_equal(r2["states"], r3["states"])


def test_bad_input_names_the_argument():
    with pytest.raises(rb.InputError,
                       match=r"^simulate: voltages: 3 values given, the vehicle 'chin2020_benchmark' has 6 thrusters$"):
        rb.simulate(voltages=[1, 2, 3])
    with pytest.raises(rb.InputError, match=r"solver 'euler'"):
        rb.simulate(solver="euler")
    with pytest.raises(rb.InputError, match=r"input_commands is 1x6, expected 2x6"):
        rb.simulate(input_times=[0, 1], input_commands=[[0] * 6])
    with pytest.raises(rb.InputError, match=r"nosuch\.yaml: cannot open file"):
        rb.simulate(vehicle="nosuch.yaml")


def test_run_errors_are_run_errors():
    # Pitching up at 3 rad/s from 1.5 rad crosses 90 deg: the Euler kinematics are singular, and the
    # run stops with a RunError naming the time (a start at the singularity is an InputError instead).
    with pytest.raises(rb.RunError, match=r"Euler kinematics singular at t = 0\.02\d* s: theta"):
        rb.simulate(initial_state=[0, 0, 0, 0, 1.5, 0, 0, 0, 0, 0, 3.0, 0], duration_s=10)
    with pytest.raises(rb.InputError, match=r"initial_state: theta = 1.5658 rad is at the Euler-angle singularity"):
        rb.simulate(initial_state=[0, 0, 0, 0, 1.5658, 0, 0, 0, 0, 0, 0, 0], duration_s=10)


def test_gil_is_released_during_a_run():
    # A long run in a thread while this thread spins: if the C++ integration held the GIL, the loop
    # would stall for about the whole run. Measured here: ~15 ms pauses (the interpreter's 5 ms switch
    # interval plus scheduling on a loaded 2-core machine) during a ~1.5 s run when released; a call
    # that holds the GIL stalls the loop for over half its duration. Hence the bound of a quarter.
    # A run in a thread must also give the same numbers as one here.
    kwargs = dict(solver="rk4", step_s=0.0005, duration_s=600, voltages=[0, 0, 2, 2, 0, 0])
    out = {}

    def work():
        t0 = time.perf_counter()
        out["r"] = rb.simulate(**kwargs)
        out["s"] = time.perf_counter() - t0

    th = threading.Thread(target=work)
    th.start()
    last, longest = time.perf_counter(), 0.0
    while th.is_alive():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    th.join()
    assert out["s"] > 0.2, "the run is too short to tell"
    assert longest < 0.25 * out["s"], f"main thread stalled {longest:.3f} s during a {out['s']:.3f} s run"
    np.testing.assert_array_equal(out["r"]["states"], rb.simulate(**kwargs)["states"])


def test_result_files_round_trip(tmp_path):
    r = rb.simulate(voltages=[0, 0, 2, 2, 0, 0], duration_s=20)
    for name in ("run.csv", "run.mat"):
        rb.write_result(r, tmp_path / name)
        back = rb.read_result(tmp_path / name)
        np.testing.assert_array_equal(back["states"], r["states"])  # both formats keep every bit
        np.testing.assert_array_equal(back["commands"], r["commands"])
    with pytest.raises(rb.InputError, match=r"'states' is 3x12, expected 201x12"):
        rb.write_result({"t": r["t"], "states": r["states"][:3], "commands": r["commands"]}, tmp_path / "x.csv")


def test_scenario_file_errors_name_file_line_and_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("duration_s: 300\nsample_time_s: fast\n")
    with pytest.raises(rb.InputError, match=rf"^{path}:2: sample_time_s: 'fast' is not a number$"):
        rb.simulate(scenario=path)
