"""rovbench: the 6-DOF benchmark ROV of Chin & Lau (2020) from Python.

The compiled extension ``rovbench._rovbench`` (python/src/) holds the library; this
package re-exports it so that ``import rovbench`` is the one name users see, beside the pure-Python
parts: ``Controller`` and ``Reference`` (controller.py), ``VecEnv``, ``Env`` and ``Box`` for learning
controllers (envs.py), the exec-protocol shim (exec_shim.py) and the Dask helpers (dask.py). Module
layout, units and errors: docs/python.md.
"""

import os as _os

# An installed package carries the fuzzy rule bases in data/fuzzy beside this file; the extension
# reads them from ROVBENCH_FUZZY_DIR (a build tree's module reads the source tree's).
_fuzzy = _os.path.join(_os.path.dirname(__file__), "data", "fuzzy")
if not _os.environ.get("ROVBENCH_FUZZY_DIR") and _os.path.isfile(_os.path.join(_fuzzy, "surge.fll")):
    _os.environ["ROVBENCH_FUZZY_DIR"] = _fuzzy

from ._rovbench import *  # noqa: F401,F403,E402  (the public API is the extension's)
from ._rovbench import __doc__ as _extension_doc  # noqa: E402
from .controller import Controller, Reference  # noqa: E402,F401  (controllers written in Python)
from .envs import Box, Env, VecEnv  # noqa: E402,F401  (environments for learning, docs/learning.md)

__doc__ = (__doc__ or "") + "\n" + (_extension_doc or "")
