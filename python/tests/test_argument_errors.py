"""Names of enumerations and the vehicle's warnings: the module parses and checks them with the app
layer (rovbench/app/requests.h), as the command line does, and its messages name the function and
the argument."""

import warnings

import pytest

import rovbench as rb


def test_enumerated_names_name_the_function_and_the_argument():
    with pytest.raises(rb.InputError, match=r"^simulate: solver 'euler' \(expected dopri5 or rk4\)$"):
        rb.simulate(solver="euler")
    with pytest.raises(rb.InputError, match=r"^simulate: interpolation 'cubic' \(expected 'previous' or 'linear'\)$"):
        rb.simulate(input_times=[0, 1], input_commands=[[0] * 6, [0] * 6], interpolation="cubic")
    with pytest.raises(rb.InputError, match=r"^run_closed_loop: allocation: unknown allocation method \"lsq\""):
        rb.run_closed_loop(allocation="lsq")
    with pytest.raises(rb.InputError, match=r"^run_closed_loop: controller: unknown controller 'pid' "):
        rb.run_closed_loop(controller="pid")
    with pytest.raises(rb.InputError, match=r"^heave_step_experiment: noise: 'loud' is not none or book$"):
        rb.heave_step_experiment(noise="loud")
    with pytest.raises(rb.InputError, match=r"^book_linear_model: plane 'diagonal' \(expected vertical or horizontal\)$"):
        rb.book_linear_model(plane="diagonal")
    with pytest.raises(rb.InputError, match=r"^montecarlo: design: unknown 'both' \(expected nominal or drawn\)$"):
        rb.montecarlo(samples=1, design="both")
    with pytest.raises(rb.InputError, match=r"^montecarlo: controllers: unknown controller 'warp-drive' "):
        rb.montecarlo(samples=1, controllers=["warp-drive"])


def test_request_rules_name_the_argument():
    with pytest.raises(rb.InputError, match=r"^simulate: voltages: give constant voltages or a schedule"):
        rb.simulate(voltages=[0] * 6, input_times=[0], input_commands=[[0] * 6])
    with pytest.raises(rb.InputError, match=r"^run_closed_loop: waypoints: give waypoints, or a target"):
        rb.run_closed_loop(target={"x": 1}, waypoints=[{"pose": {"x": 1}}])
    with pytest.raises(rb.InputError, match=r"^run_closed_loop: allocation_weights: 2 weights given, the vehicle has 6"):
        rb.run_closed_loop(allocation="weighted", allocation_weights=[1, 1])


def test_vehicle_warnings_are_python_warnings():
    v = rb.Vehicle.benchmark()
    v.weight_N = 700.0  # weighed in water, say: legal, but not m g
    with pytest.warns(UserWarning, match=r"^vehicle 'chin2020_benchmark': weight_N = 700 N differs"):
        rb.simulate(vehicle=v, duration_s=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rb.simulate(duration_s=1)  # the benchmark has none
        with pytest.raises(UserWarning, match=r"weight_N"):
            rb.run_closed_loop(vehicle=v, duration_s=1)
