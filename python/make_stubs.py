"""Writes rovbench/_rovbench.pyi from the built extension (mypy's stubgen), then rewrites pybind11's
Eigen shapes, which are not Python (numpy.ndarray[numpy.float64[m,n]]), as numpy.typing.NDArray.

Usage: make_stubs.py OUTPUT_DIR   (with the built package on PYTHONPATH)
Debian's mypy is compiled by mypyc, which `python3 -m mypy.stubgen` cannot run, so main() is called.
"""
import os
import re
import sys

# This file sits beside the source package python/rovbench, which has no extension in it: the built
# package on PYTHONPATH must be the one imported.
here = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != here]

from mypy.stubgen import main  # noqa: E402

out = sys.argv[1]
main(["--quiet", "-m", "rovbench._rovbench", "-o", out])
path = os.path.join(out, "rovbench", "_rovbench.pyi")
with open(path, encoding="utf-8") as f:
    text = f.read()
text = re.sub(r"numpy\.ndarray\[numpy\.(float64|complex128)\[[^\]]*\](, flags\.[a-z_]+)*\]",
              r"numpy.typing.NDArray[numpy.\1]", text)
text = text.replace("import numpy\n", "import numpy\nimport numpy.typing\n", 1)
with open(path, "w", encoding="utf-8") as f:
    f.write(text)
