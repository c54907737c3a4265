"""Controllers written in Python (rovbench.Controller): in run_closed_loop and montecarlo, their errors,
and the exec-protocol shim (python -m rovbench.exec_shim) that runs one in a worker process."""

import functools
import json
import math
import os
import subprocess
import sys
import textwrap
import threading

import numpy as np
import pytest

import rovbench as rb

KP = np.array([20.0, 20.0, 20.0, 20.0, 20.0, 20.0])  # [N/m, N m/rad]
KD = np.array([40.0, 40.0, 40.0, 20.0, 20.0, 20.0])  # [N s/m, N m s/rad]


def pd_wrench(state, eta_d):
    """A PD law on the pose error, the translation rotated into the body frame by the yaw."""
    eta, nu = state[:6], state[6:]
    e = eta_d - eta
    e[3:] = (e[3:] + math.pi) % (2 * math.pi) - math.pi
    c, s = math.cos(eta[5]), math.sin(eta[5])
    body = np.array([c * e[0] + s * e[1], -s * e[0] + c * e[1], e[2], e[3], e[4], e[5]])
    return KP * body - KD * nu


class PD(rb.Controller):
    def __init__(self):
        self.calls = 0
        self.resets = 0
        self.info = None

    def reset(self):
        self.calls = 0
        self.resets += 1

    def start(self, info):
        self.info = info

    def update(self, t, dt, state, reference):
        assert state.dtype == np.float64 and state.shape == (12,)
        assert reference.eta.shape == reference.eta_dot.shape == reference.eta_ddot.shape == (6,)
        self.calls += 1
        return pd_wrench(state, reference.eta)


def test_a_python_pd_reaches_towards_the_target_with_its_own_law():
    ctl = PD()
    r = rb.run_closed_loop(controller=ctl, duration_s=20.0)
    n = 2001
    assert r["label"] == "PD" and r["states"].shape == (n, 12)
    # The instance was used as it is: reset once, told about the run, called at every sample.
    assert ctl.resets == 1 and ctl.calls == n
    assert sorted(ctl.info) == ["control_period_s", "scenario", "thrusters"]
    assert ctl.info["control_period_s"] == 0.01 and ctl.info["thrusters"] == 6
    x0, y0 = r["states"][0, :2]
    x1, y1 = r["states"][-1, :2]
    assert (x0, y0) == (0.0, 0.0) and x1 > 1.0 and y1 > 1.0
    # The harness logs what update returned, on the states and reference it passed: the same law on
    # the log gives the same wrench at every sample.
    expected = np.array([pd_wrench(s, e) for s, e in zip(r["states"], r["reference"])])
    np.testing.assert_allclose(r["tau_demand"], expected, rtol=0, atol=1e-12)
    # A class gives a fresh instance per run, with the same result as the instance.
    again = rb.run_closed_loop(controller=PD, duration_s=20.0, label="pd-py")
    assert again["label"] == "pd-py"
    np.testing.assert_array_equal(again["states"], r["states"])


def test_a_factory_builds_each_run_and_its_name_labels_it():
    def make_pd(log):
        log.append(PD())
        return log[-1]

    made = []
    soft = functools.partial(make_pd, made)
    soft.name = "pd-soft"
    r = rb.run_closed_loop(controller=soft, duration_s=1.0)
    assert r["label"] == "pd-soft" and len(made) == 1 and made[0].calls == 101
    assert rb.montecarlo(samples=2, controllers=[soft], duration_s=1.0)["controllers"] == ["pd-soft"]
    # A fresh instance for each sample's run (and possibly one more to check the study first).
    assert len(made) - 1 >= 2


def test_commands_output_goes_to_the_thrusters_unallocated():
    u = np.array([0.0, 0.0, 2.0, 2.0, 0.0, 0.0])  # Sect. 2.7: the heave thrusters at 2 V

    class Heave(rb.Controller):
        output = "commands"
        name = "heave-2v"

        def update(self, t, dt, state, reference):
            return list(u)

    r = rb.run_closed_loop(controller=Heave, duration_s=5.0)
    assert r["label"] == "heave-2v"
    np.testing.assert_array_equal(r["commands"], np.tile(u, (501, 1)))
    v = rb.Vehicle.benchmark()
    np.testing.assert_allclose(r["tau_demand"][-1], v.thruster_gain * v.thruster_matrix @ u, rtol=1e-14)
    assert abs(r["states"][-1, 2]) > 1e-3  # it moved in heave


class FailsAtOne(rb.Controller):
    def update(self, t, dt, state, reference):
        if t >= 1.0:
            raise ZeroDivisionError("the user's bug")
        return np.zeros(6)


def test_an_exception_in_update_names_the_time_and_carries_the_traceback():
    with pytest.raises(rb.RunError) as info:
        rb.run_closed_loop(controller=FailsAtOne, duration_s=5.0)
    message = str(info.value)
    assert "controller 'FailsAtOne': update() raised an exception at t = 1 s" in message
    assert "Traceback (most recent call last)" in message
    assert 'raise ZeroDivisionError("the user\'s bug")' in message  # the source line of the raise
    assert message.rstrip().endswith("ZeroDivisionError: the user's bug")


def test_ctrl_c_in_a_controller_stays_a_keyboard_interrupt():
    class Interrupted(rb.Controller):
        def update(self, t, dt, state, reference):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        rb.run_closed_loop(controller=Interrupted, duration_s=1.0)


@pytest.mark.parametrize(
    "value, complaint",
    [
        (np.zeros(5), "returned 5 values; expected a sequence of 6 numbers"),
        ([0.0] * 7, "returned 7 values; expected a sequence of 6 numbers"),
        (None, "returned None (a NoneType)"),
        ("abcdef", "returned 'abcdef' (a str)"),
        ([0, 0, "x", 0, 0, 0], "returned 'x' at index 2, which is not a number"),
    ],
)
def test_a_wrong_return_value_fails_naming_it(value, complaint):
    class Wrong(rb.Controller):
        def update(self, t, dt, state, reference):
            return value

    with pytest.raises(rb.RunError, match=r"controller 'Wrong': update\(\) at t = 0 s ") as info:
        rb.run_closed_loop(controller=Wrong, duration_s=1.0)
    assert complaint in str(info.value)


def test_a_non_finite_wrench_gets_the_harness_message():
    class Nan(rb.Controller):
        def update(self, t, dt, state, reference):
            return [0, 0, 0, 0, 0, math.nan] if t > 0.5 else [0] * 6

    with pytest.raises(rb.RunError, match=r"controller 'Nan' returned a non-finite wrench at t = 0.51 s "
                                          r"\(component 6 = nan\); it was not sent to the thrusters"):
        rb.run_closed_loop(controller=Nan, duration_s=1.0)


def test_bad_controllers_are_input_errors():
    class NoUpdate(rb.Controller):
        pass

    with pytest.raises(rb.InputError, match=r"controller class NoUpdate lacks update\(self, t, dt, state, "
                                            r"reference\)"):
        rb.run_closed_loop(controller=NoUpdate, duration_s=1.0)

    class BadOutput(PD):
        output = "volts"

    with pytest.raises(rb.InputError, match=r"output must be 'wrench' or 'commands', got 'volts'"):
        rb.run_closed_loop(controller=BadOutput, duration_s=1.0)
    with pytest.raises(rb.InputError, match=r"run_closed_loop: gains: apply to the built-in"):
        rb.run_closed_loop(controller=PD, gains={"kp": 1.0})
    with pytest.raises(TypeError, match=r"run_closed_loop: controller: expected a controller name"):
        rb.run_closed_loop(controller=42)

    def broken():
        raise RuntimeError("no hardware")

    with pytest.raises(rb.InputError, match=r"(?s)controller factory broken could not be made:.*no hardware"):
        rb.run_closed_loop(controller=broken, duration_s=1.0)


def test_montecarlo_takes_classes_and_threads_change_no_bit():
    study = dict(samples=4, controllers=["pid-p", PD], seed=3, duration_s=10.0)
    one = rb.montecarlo(threads=1, **study)
    two = rb.montecarlo(threads=2, **study)
    assert one["controllers"] == ["pid-p", "PD"]
    assert one["ok"].all(), one["reason"]
    for key in ("drawn", "ok", "values"):
        assert one[key].tobytes() == two[key].tobytes(), key
    # PD's runs differ from PID-P's: the class did run.
    assert not np.array_equal(one["values"][:, 0], one["values"][:, 1])
    with pytest.raises(rb.InputError, match=r"montecarlo: controllers: pass the class PD .*not an instance"):
        rb.montecarlo(samples=1, controllers=[PD()], duration_s=1.0)


class ThreadBound(rb.Controller):
    """Fails unless every update of a run sees the thread state its start saw."""

    def start(self, info):
        self.local = threading.local()
        self.local.run = id(self)

    def update(self, t, dt, state, reference):
        if getattr(self.local, "run", None) != id(self):
            raise AssertionError(f"a new Python thread state at t = {t}")
        return pd_wrench(state, reference.eta)


def test_a_worker_thread_keeps_its_python_thread_state_for_a_run():
    r = rb.montecarlo(samples=4, controllers=[ThreadBound], duration_s=1.0, threads=2)
    assert r["ok"].all(), r["reason"]


def test_a_failing_python_controller_fails_its_montecarlo_samples_only():
    r = rb.montecarlo(samples=2, controllers=["pid-p", FailsAtOne], duration_s=2.0, threads=2)
    assert r["ok"][:, 0].all() and not r["ok"][:, 1].any()
    assert all("ZeroDivisionError: the user's bug" in row[1] for row in r["reason"])


# ---- The exec-protocol shim ----------------------------------------------------------------------

SHIM_CONTROLLER = textwrap.dedent(
    """
    import rovbench

    class Spring(rovbench.Controller):
        def reset(self):
            print("reset on stderr, not on the protocol")
            self.started = None

        def start(self, info):
            self.started = info

        def update(self, t, dt, state, reference):
            if t < 0:
                raise ValueError("negative time")
            k = self.started["thrusters"]
            return list(2.0 * (reference.eta - state[:6])) if k == 6 else [float("nan")] * 6

    class NoUpdate:
        pass
    """
)


def shim(*args, stdin=""):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, "-m", "rovbench.exec_shim", *map(str, args)], input=stdin,
                          capture_output=True, text=True, timeout=60, env=env)


def step(t, state, eta):
    return {"type": "step", "t": t, "dt": 0.01, "state": state, "extra": 1,
            "reference": {"eta": eta, "eta_dot": [0] * 6, "eta_ddot": [0] * 6}}


def exchange(*messages):
    return "".join(json.dumps(m) + "\n" for m in messages)


def test_exec_shim_speaks_the_protocol(tmp_path):
    path = tmp_path / "spring.py"
    path.write_text(SHIM_CONTROLLER)
    start = {"type": "start", "scenario": "book", "control_period_s": 0.01, "thrusters": 6, "vehicle": {}}
    r = shim(path, "Spring", stdin=exchange(start, step(0.0, [0.5] + [0] * 11, [2, 2, 0, 0, 0, 0]),
                                              {"type": "stop"}))
    assert r.returncode == 0, r.stderr
    lines = [json.loads(line) for line in r.stdout.splitlines()]
    assert lines == [{"type": "ready", "output": "wrench"}, {"wrench": [3.0, 4.0, 0.0, 0.0, 0.0, 0.0]}]
    assert "reset on stderr" in r.stderr
    # A non-finite value goes out as null, for the harness to reject.
    start["thrusters"] = 4
    r = shim(path, "Spring", stdin=exchange(start, step(0.0, [0] * 12, [0] * 6), {"type": "stop"}))
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[1]) == {"wrench": [None] * 6}


def test_exec_shim_reports_an_exception_and_exits_1(tmp_path):
    path = tmp_path / "spring.py"
    path.write_text(SHIM_CONTROLLER)
    start = {"type": "start", "scenario": "", "control_period_s": 0.01, "thrusters": 6}
    r = shim(path, "Spring", stdin=exchange(start, step(-1.0, [0] * 12, [0] * 6), {"type": "stop"}))
    assert r.returncode == 1
    ready, error = [json.loads(line) for line in r.stdout.splitlines()]
    assert ready["type"] == "ready" and error["type"] == "error"
    assert 'raise ValueError("negative time")' in error["message"]
    assert error["message"].rstrip().endswith("ValueError: negative time")
    assert "ValueError: negative time" in r.stderr
    # A step before start is the harness's mistake: the message says so, without a traceback.
    r = shim(path, "Spring", stdin=exchange(step(0.0, [0] * 12, [0] * 6)))
    assert r.returncode == 1
    assert json.loads(r.stdout) == {"type": "error",
                                    "message": "rovbench.exec_shim: protocol error: a step before start"}


def test_exec_shim_check(tmp_path):
    path = tmp_path / "spring.py"
    path.write_text(SHIM_CONTROLLER)
    assert shim("--check", path, "Spring").returncode == 0
    for cls, message in [("Missing", f"{path}: no class Missing"),
                         ("NoUpdate", f"{path}: class NoUpdate lacks update(self, t, dt, state, reference)")]:
        r = shim("--check", path, cls)
        assert (r.returncode, r.stderr.strip()) == (2, message)
    r = shim("--check", tmp_path / "absent.py", "Spring")
    assert (r.returncode, r.stderr.strip()) == (2, f"{tmp_path / 'absent.py'}: no such file")
    broken = tmp_path / "broken.py"
    broken.write_text("def (:\n")
    r = shim("--check", broken, "Spring")
    assert r.returncode == 2 and r.stderr.startswith(f"{broken}: cannot import: SyntaxError")
    assert len(r.stderr.strip().splitlines()) == 1
