"""MATLAB interchange from Python and the command line; scipy.io (when installed) is an independent
MAT reader and writer, standing in for MATLAB."""

import numpy as np
import pytest

import rovbench as rb

BENCH = rb.Vehicle.benchmark()


def book_variables():
    """What the book's rovmodel75kg.mat holds, in its scripts' names and signs (Sect. 4.1)."""
    return {
        "m": 75.0, "W": 735.75, "B": 735.75, "zb": -0.397,
        "M": BENCH.rigid_body_mass(),  # rigid body: the script forms ML = M - Ma
        "Ma": -BENCH.added_mass,  # the derivatives X_udot ... (negative), Xudot = Ma(1,1)
        "DL": BENCH.linear_damping, "DQ": BENCH.quadratic_damping, "T": BENCH.thruster_matrix,
    }


def test_written_file_reads_in_scipy_with_the_book_semantics(tmp_path):
    sio = pytest.importorskip("scipy.io")
    path = tmp_path / "rov.mat"
    rb.write_vehicle_mat(BENCH, path)
    d = sio.loadmat(path)
    # The script of Sect. 4.1 on this file: ML = M - Ma is the total mass matrix, -zb*W the
    # restoring stiffness G_L = 292.09 N m (Eq. 1.99).
    np.testing.assert_array_equal(d["M"] - d["Ma"], BENCH.mass_matrix())
    assert -d["zb"][0, 0] * d["W"][0, 0] == pytest.approx(292.09, abs=0.005)
    assert d["m"][0, 0] - d["Ma"][2, 2] == 75.0 + 126.144  # the script's (m(1) - Zwdot)
    assert str(d["name"][0]) == "chin2020_benchmark"
    ss_path = tmp_path / "lin.mat"
    rb.book_linear_model(u_o=0.001, w_o=0.05, psi_o=np.pi / 2).save_mat(ss_path)
    s = sio.loadmat(ss_path)
    assert [str(c[0]) for c in s["StateName"].ravel()] == ["u", "v", "w", "p", "q", "r"]
    assert s["Ts"][0, 0] == 0.0 and s["A"].shape == (6, 6)


def test_scipy_written_book_file_reads_as_the_benchmark(tmp_path):
    sio = pytest.importorskip("scipy.io")
    path = tmp_path / "rovmodel75kg.mat"
    sio.savemat(path, book_variables())
    v = rb.read_vehicle_mat(path)
    assert rb.Vehicle.load(path) == v  # Vehicle.load dispatches on .mat
    assert v.name == "rovmodel75kg"  # the file's stem: the book's file has no name
    v.name = BENCH.name
    assert v == BENCH  # exactly: defaults g = 9.81, f_T = 1, +-100 V are the book's


def test_missing_and_bad_variables_name_the_file(tmp_path):
    sio = pytest.importorskip("scipy.io")
    variables = book_variables()
    del variables["DQ"]
    path = tmp_path / "partial.mat"
    sio.savemat(path, variables)
    with pytest.raises(rb.InputError, match=rf"^{path}: DQ: missing"):
        rb.read_vehicle_mat(path)
    variables = book_variables()
    variables["Ma"] = BENCH.added_mass  # M_A stored without the book's sign
    sio.savemat(path, variables)
    with pytest.raises(rb.InputError, match=r"Ma: diagonal entry \(1,1\) = 20.392 is positive"):
        rb.read_vehicle_mat(path)


def test_cli_converts_yaml_and_mat(cli, tmp_path, repo):
    mat = tmp_path / "rov.mat"
    yaml = tmp_path / "rov.yaml"
    cli("vehicle", "show", "--vehicle", repo / "vehicles" / "chin2020_benchmark.yaml", "--out", mat)
    assert rb.read_vehicle_mat(mat) == BENCH
    cli("vehicle", "show", "--vehicle", mat, "--out", yaml)
    assert rb.Vehicle.load(yaml) == BENCH
    assert cli("vehicle", "show", "--vehicle", mat).stdout == BENCH.to_yaml()
    bad = cli("vehicle", "show", "--out", tmp_path / "rov.txt", check=False)
    assert bad.returncode == 2 and "--out: " in bad.stderr and not (tmp_path / "rov.txt").exists()
    # Every --vehicle accepts the MAT file: the simulate run on it equals the run on the YAML.
    out = tmp_path / "run.mat"
    cli("simulate", "--vehicle", mat, "--voltages", "0,0,2,2,0,0", "--duration", "50", "--out", out, "--quiet")
    r = rb.read_result(out)
    np.testing.assert_array_equal(r["states"], rb.simulate(vehicle=yaml, voltages=[0, 0, 2, 2, 0, 0],
                                                           duration_s=50)["states"])
