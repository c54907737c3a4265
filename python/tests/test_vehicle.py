"""Vehicles from Python: the benchmark's numbers, properties and their shapes, YAML, MAT and pickle
round trips (exact), and errors that name the file and the key or variable."""

import copy
import pickle

import numpy as np
import pytest

import rovbench as rb


def test_module_and_exceptions():
    # The two library errors are the built-in types Python code already catches.
    assert issubclass(rb.InputError, ValueError)
    assert issubclass(rb.RunError, RuntimeError)
    assert rb.STATE_NAMES == ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
    assert "SI units" in rb.__doc__
    # Docstrings carry the units (the contract of docs/python.md).
    assert "[kg]" in rb.Vehicle.mass_kg.__doc__
    assert "[m]" in rb.Vehicle.r_b_m.__doc__
    assert "[V]" in rb.simulate.__doc__


def test_benchmark_numbers_and_shapes():
    v = rb.Vehicle.benchmark()
    # docs/model.md / Table 3.11, exactly (the C++ vehicle holds these decimals).
    assert v.mass_kg == 75.0 and v.weight_N == 735.75 and v.buoyancy_N == 735.75
    assert v.thruster_count == 6
    assert v.inertia_kg_m2.shape == (3, 3) and v.inertia_kg_m2[1, 2] == 0.01
    assert v.r_b_m.shape == (3,) and v.r_b_m[2] == -0.397
    np.testing.assert_array_equal(np.diag(v.added_mass), [20.392, 53.435, 126.144, 2.802, 13.703, 5.263])
    np.testing.assert_array_equal(np.diag(v.linear_damping), [3.221, 3.291, 5.682, 0, 0, 0])
    np.testing.assert_array_equal(np.diag(v.quadratic_damping), [105.3, 139.6, 273.8, 0, 0, 6.079])
    assert v.thruster_matrix.shape == (6, 6)
    np.testing.assert_array_equal(v.command_max_V, np.full(6, 100.0))
    # M = M_RB + M_A (Eq. 1.29): 75 + 126.144 in heave.
    assert v.mass_matrix().shape == (6, 6) and v.mass_matrix()[2, 2] == 75.0 + 126.144
    assert v.rigid_body_mass()[0, 0] == 75.0


def test_arrays_are_read_only_and_assignment_is_checked():
    v = rb.Vehicle.benchmark()
    with pytest.raises(ValueError, match="read-only"):
        v.added_mass[2, 2] = 1.0  # would otherwise edit a temporary copy silently
    a = v.added_mass.copy()
    a[2, 2] = 130.0
    v.added_mass = a
    assert v.added_mass[2, 2] == 130.0
    v.linear_damping = [1, 2, 3, 4, 5, 6]  # 6 numbers: a diagonal, as in vehicle files
    np.testing.assert_array_equal(v.linear_damping, np.diag([1.0, 2, 3, 4, 5, 6]))
    with pytest.raises(rb.InputError, match=r"added_mass: expected a 6x6 matrix or 6 diagonal entries, got 5x5"):
        v.added_mass = np.eye(5)
    with pytest.raises(rb.InputError, match=r"thruster_matrix: expected 6 x n"):
        v.thruster_matrix = np.ones((4, 6))
    with pytest.raises(rb.InputError, match=r"r_b_m: expected 3 values, got 2"):
        v.r_b_m = [0.0, 1.0]


def test_validation_names_the_field():
    v = rb.Vehicle.benchmark()
    v.mass_kg = -1.0
    with pytest.raises(rb.InputError, match=r"my rov: mass_kg: must be a positive finite number, got -1"):
        v.validate("my rov")
    # A run validates too: the vehicle never reaches the integrator.
    with pytest.raises(rb.InputError, match=r"mass_kg"):
        rb.simulate(vehicle=v, duration_s=1)


@pytest.mark.parametrize("suffix", [".yaml", ".mat"])
def test_round_trip_is_exact(tmp_path, suffix):
    v = rb.Vehicle.benchmark()
    v.name = "edited"
    v.r_g_m = [0.01 / 3, 0.0, 0.02 / 7]  # long binary expansions: a lossy format would show
    a = v.added_mass.copy()
    a[0, 4] = a[4, 0] = 1.0 / 3
    v.added_mass = a
    v.command_min_V = np.full(6, -50.0 / 3)
    path = tmp_path / ("rov" + suffix)
    v.save(path)
    back = rb.Vehicle.load(path)
    assert back == v  # every field, exactly
    back.mass_kg = 76.0
    assert back != v  # and the comparison does look at the numbers


def test_copy_and_pickle_are_exact():
    v = rb.Vehicle.benchmark()
    assert pickle.loads(pickle.dumps(v)) == v
    c = copy.deepcopy(v)
    c.weight_N = 1.0
    assert v.weight_N == 735.75  # a real copy


def test_load_errors_name_file_line_and_key(tmp_path):
    text = rb.Vehicle.benchmark().to_yaml().replace("mass_kg: 75", "mass_kg: heavy")
    path = tmp_path / "rov.yaml"
    path.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.startswith("mass_kg"))
    with pytest.raises(rb.InputError) as e:
        rb.Vehicle.load(path)
    assert str(e.value).startswith(f"{path}:{line}: mass_kg:")
    with pytest.raises(rb.InputError, match=r"nothere\.yaml: cannot open file"):
        rb.Vehicle.load(tmp_path / "nothere.yaml")
    with pytest.raises(rb.InputError, match=r"rov\.txt: unknown vehicle format '\.txt'"):
        rb.Vehicle.benchmark().save(tmp_path / "rov.txt")
    assert not (tmp_path / "rov.txt").exists()


def test_shipped_vehicle_file_is_the_benchmark(repo):
    v = rb.Vehicle.load(repo / "vehicles" / "chin2020_benchmark.yaml")
    assert v == rb.Vehicle.benchmark()
    assert rb.Vehicle.from_yaml(v.to_yaml()) == v
