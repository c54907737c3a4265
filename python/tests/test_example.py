"""The notebook-style example reproduces Figs. 2.24-2.25 and the Sect. 4.1 comparison."""

import os
import subprocess
import sys
import time

import numpy as np
import pytest

import rovbench as rb


def test_book_figure_script(repo, tmp_path):
    script = repo / "examples" / "python" / "book_figure.py"
    start = time.perf_counter()
    # The interpreter and the module path of this test run (CTest sets PYTHONPATH).
    r = subprocess.run([sys.executable, str(script), str(tmp_path / "out")], capture_output=True, text=True,
                       timeout=60, env=dict(os.environ))
    elapsed = time.perf_counter() - start
    assert r.returncode == 0, r.stderr
    assert elapsed < 60
    # The numbers the book's Sects. 2.7 and 4.1 give: steady heave 0.1109 m/s, linear model 0.704 m/s.
    assert "w = 0.1109 m/s" in r.stdout and "w = 0.704 m/s" in r.stdout
    result = rb.read_result(tmp_path / "out" / "sect2_7_heave.mat")
    np.testing.assert_array_equal(result["states"], rb.simulate(voltages=[0, 0, 2, 2, 0, 0])["states"])
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        pytest.skip("python3-matplotlib is not installed: the script writes no PNG")
    for name in ("fig2_24_velocity.png", "fig2_25_position.png", "fig4_2_linear_vs_nonlinear.png"):
        png = (tmp_path / "out" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000, name  # a real image, not an empty canvas
