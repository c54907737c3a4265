"""The benchmark suite from Python (rovbench.suite_list, rovbench.suite_run): the same scorecard as the
command line's, Python controllers scored in the interpreter, their failures recorded as results."""

import importlib.util
import json

import pytest

import rovbench as rb


def load_example(repo):
    spec = importlib.util.spec_from_file_location("pid_controller", repo / "examples" / "python" / "pid_controller.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_list_has_every_scenario_of_v1():
    names = [s["name"] for s in rb.suite_list()]
    assert len(names) == 17
    assert {"book_task", "uncertain_vehicles", "lost_thruster", "tether_current"} <= set(names)
    family = next(s for s in rb.suite_list() if s["name"] == "uncertain_vehicles")
    assert family["samples"] == 20 and family["weight"] == 2


def test_the_scorecard_is_the_command_lines(cli, tmp_path):
    """One library under both front ends: the same controller gives the same scorecard, to the byte."""
    r = rb.suite_run("pid-p", scenarios=["depth_step", "lost_thruster"], out=tmp_path / "py")
    cli("suite", "run", "--controller", "pid-p", "--scenarios", "depth_step,lost_thruster", "--quiet",
        "--out", tmp_path / "cli")
    assert (tmp_path / "py" / "scorecard.json").read_bytes() == (tmp_path / "cli" / "scorecard.json").read_bytes()
    assert r["scorecard"] == json.loads((tmp_path / "cli" / "scorecard.json").read_text())
    assert (tmp_path / "py" / "report.html").stat().st_size > 10000
    assert r["timing"]["threads"] == 1


def test_a_python_class_is_scored_in_the_interpreter(repo):
    example = load_example(repo)
    r = rb.suite_run(example.EarthPid, scenarios=["depth_step"], baseline=False)
    card = r["scorecard"]
    assert card["controller"]["kind"] == "python"
    assert card["controller"]["label"] == "EarthPid"
    s = card["scenarios"][0]
    assert s["success"], s["failure"]
    assert 0 < s["score"] <= 100
    # The law settles the 2 m depth step: the final error is far inside the 0.1 m criterion.
    assert s["metrics"]["position_final"] < 0.01


class RaisesAtOneSecond(rb.Controller):
    def update(self, t, dt, state, reference):
        if t >= 1.0:
            return 1 / 0
        return [0.0] * 6


def test_a_failing_python_controller_is_a_result_with_its_traceback():
    r = rb.suite_run(RaisesAtOneSecond, scenarios=["depth_step", "heading_step"], baseline=False)
    card = r["scorecard"]
    assert card["score"] == 0
    for s in card["scenarios"]:
        assert not s["success"]
        assert "ZeroDivisionError" in s["failure"], s["failure"]
        assert "t = 1" in s["failure"], s["failure"]


def test_a_controller_that_raises_in_one_scenario_fails_only_that_one(repo):
    """The exception fails the run where it was raised, with its traceback; the other runs complete."""
    example = load_example(repo)

    class RaisesOnAHeading(example.EarthPid):
        def update(self, t, dt, state, reference):
            if reference.eta[5] != 0:
                raise ValueError("no heading control")
            return super().update(t, dt, state, reference)

    r = rb.suite_run(RaisesOnAHeading, scenarios=["depth_step", "heading_step"], baseline=False, threads=2)
    depth, heading = r["scorecard"]["scenarios"]
    assert depth["success"], depth["failure"]
    assert depth["score"] > 0
    assert not heading["success"]
    assert "ValueError: no heading control" in heading["failure"], heading["failure"]
    assert heading["metrics"]["position_iae"] is None


def test_bad_arguments_are_value_errors():
    with pytest.raises(ValueError, match="nope"):
        rb.suite_run("pid-p", scenarios=["nope"])
    with pytest.raises(ValueError, match="no-such"):
        rb.suite_run("no-such")
    with pytest.raises(ValueError, match="class"):
        rb.suite_run(RaisesAtOneSecond())  # an instance: every run needs a fresh one
    with pytest.raises(ValueError, match="preset"):
        rb.suite_run(RaisesAtOneSecond, preset="book")
