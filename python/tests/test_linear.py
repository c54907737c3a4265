"""Linear models from Python: the book's Eq. 4.2, the exact Jacobian against finite differences,
analysis results against independent numpy computations, and the MAT interchange with the CLI."""

import pickle

import numpy as np
import pytest

import rovbench as rb

SECT_4_1 = dict(u_o=0.001, w_o=0.05, psi_o=np.pi / 2)  # the operating point of the book's script


def test_book_model_reproduces_eq_4_2():
    ss = rb.book_linear_model(**SECT_4_1)
    A, B = ss.A, ss.B
    assert A.shape == (6, 6) and B.shape == (6, 6) and ss.C.shape == (6, 6) and ss.D.shape == (6, 6)
    assert ss.states == ["u", "v", "w", "p", "q", "r"] and ss.inputs == ["u1", "u2", "u3", "u4", "u5", "u6"]
    # Eq. 4.2 as docs/model.md erratum 5 lists it, printed to 4 decimals: half a unit of the last digit.
    tol = 5e-5
    np.testing.assert_allclose(np.diag(A), [-0.0338, -0.0256, -0.0282, 0, 0, 0], atol=tol)
    for (i, j), value in {(1, 5): -0.1054, (2, 4): 0.0783, (2, 6): -0.0007, (3, 5): 0.0005, (4, 2): -1.8933,
                          (5, 1): 0.5887, (5, 3): -0.0056, (6, 1): -0.0008, (6, 2): 0.0136}.items():
        assert A[i - 1, j - 1] == pytest.approx(value, abs=tol), (i, j)
    assert B[3, 0] == pytest.approx(0.0206, abs=tol)  # printed 0.0207 in the book (docs/model.md)
    poles = ss.poles()
    expected = [-0.0282, -0.0169 - 0.2486j, -0.0169 + 0.2486j, -0.0128 - 0.3848j, -0.0128 + 0.3848j, 0]
    np.testing.assert_allclose(poles, expected, atol=tol)
    modes = ss.modes()
    assert modes["stability"] == "marginally stable" and len(modes["modes"]) == 6
    assert ss.controllability()["rank"] == 6 and ss.observability()["rank"] == 6
    assert ss.condition_number() > 1e15  # A is singular (a zero eigenvalue): rounding noise, item 9
    assert ss.transmission_zeros().size == 0


def central_jacobian(f, x, h):
    cols = []
    for k in range(x.size):
        e = np.zeros_like(x)
        e[k] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.array(cols).T


def test_exact_linearisation_matches_central_differences():
    rng = np.random.default_rng(20201234)
    v = rb.Vehicle.benchmark()
    for _ in range(3):
        x0 = np.concatenate([rng.uniform(-5, 5, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 6)])
        u0 = rng.uniform(-20, 20, 6)
        current = rng.uniform(-0.3, 0.3, 3)
        ss = rb.linearize(v, x0=x0, u0=u0, current_ned_m_s=current)
        assert ss.A.shape == (12, 12) and ss.B.shape == (12, 6)
        A = central_jacobian(lambda x: rb.state_derivative(v, x, u0, current), x0, 1e-6)
        B = central_jacobian(lambda u: rb.state_derivative(v, x0, u, current), u0, 1e-4)
        # Central differences err by O(h^2) (~1e-12 here) plus rounding eps |f| / h (~1e-10 for
        # |f| ~ 1, h = 1e-6); 1e-7 leaves room and would still catch any wrong term.
        np.testing.assert_allclose(ss.A, A, atol=1e-7, rtol=1e-7)
        np.testing.assert_allclose(ss.B, B, atol=1e-7, rtol=1e-7)


def test_at_rest_the_jacobian_is_the_book_model():
    # Coriolis and quadratic damping have zero slope at nu = 0, so the velocity block of the exact
    # model is -M^-1 D_L: the book's model at u_o = w_o = 0 (docs/analysis.md). Rounding only.
    exact = rb.linearize()
    book = rb.book_linear_model()
    np.testing.assert_allclose(exact.A[6:, 6:], book.A, atol=1e-15)
    np.testing.assert_allclose(exact.B[6:, :], book.B, atol=1e-15)
    vertical = rb.linearize(plane="vertical", x0=np.r_[np.zeros(6), 0.3, 0, 0.1, 0, 0, 0])
    assert vertical.states == ["x", "z", "theta", "u", "w", "q"]


def test_frequency_response_matches_numpy():
    ss = rb.book_linear_model(**SECT_4_1)
    w = np.logspace(-2, 1, 7)
    G = ss.frequency_response(w)
    assert G.shape == (7, 6, 6) and G.dtype == complex
    A, B, C, D = ss.A, ss.B, ss.C, ss.D
    for k, wk in enumerate(w):
        ref = C @ np.linalg.solve(1j * wk * np.eye(6) - A, B) + D
        np.testing.assert_allclose(G[k], ref, rtol=1e-10, atol=1e-14)
    tf = ss.transfer_function()
    assert tf["num"].shape == (6, 6, 7) and tf["den"].shape == (7,)
    s = 1j * w[3]
    ratio = np.polyval(tf["num"][2, 2], s) / np.polyval(tf["den"], s)
    assert ratio == pytest.approx(G[3, 2, 2], rel=1e-8)  # polynomial evaluation loses a few digits
    sv = ss.singular_values(w)
    assert sv["singular_values"].shape == (7, 6)
    np.testing.assert_allclose(sv["singular_values"][3], np.linalg.svd(G[3], compute_uv=False), rtol=1e-10)
    with pytest.raises(rb.InputError, match=r"frequency_response: w_rad_s"):
        ss.frequency_response([1.0, 0.5])


def test_state_space_construction_and_discretisation():
    ss = rb.StateSpace([[-1.0]], [[1.0]])
    assert ss.states == ["x1"] and ss.inputs == ["u1"] and ss.outputs == ["y1"] and ss.C[0, 0] == 1.0
    d = ss.discretize(0.1)
    # x' = -x + u held over 0.1 s: Ad = e^-0.1, Bd = 1 - e^-0.1 (closed form).
    assert d.A[0, 0] == pytest.approx(np.exp(-0.1), rel=1e-14)
    assert d.B[0, 0] == pytest.approx(1 - np.exp(-0.1), rel=1e-12)
    assert d.sample_time_s == 0.1
    with pytest.raises(rb.InputError, match=r"StateSpace: state-space model: B has 2 rows, A has 1"):
        rb.StateSpace([[-1.0]], [[1.0], [2.0]])
    back = pickle.loads(pickle.dumps(d))
    np.testing.assert_array_equal(back.A, d.A)
    assert back.sample_time_s == 0.1
    resp = ss.response(t=[0.0, 1.0, 2.0], u=[1.0])
    np.testing.assert_allclose(resp[:, 0], 1 - np.exp(-np.array([0.0, 1.0, 2.0])), rtol=1e-12, atol=1e-15)


def test_mat_round_trip_and_cli_mat_out(tmp_path, cli):
    ss = rb.book_linear_model(**SECT_4_1)
    path = tmp_path / "lin.mat"
    ss.save_mat(path)
    back = rb.StateSpace.load_mat(path)
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(back, name), getattr(ss, name))  # exact: doubles as stored
    assert back.states == ss.states and back.inputs == ss.inputs and back.outputs == ss.outputs
    # `rovbench analyze --mat-out` writes the same model (the same library call).
    cli_path = tmp_path / "cli.mat"
    cli("analyze", "--operating-point", f"u=0.001,w=0.05,psi={np.pi / 2!r}", "--mat-out", cli_path)
    from_cli = rb.read_state_space_mat(cli_path)
    np.testing.assert_array_equal(from_cli.A, ss.A)
    np.testing.assert_array_equal(from_cli.B, ss.B)
