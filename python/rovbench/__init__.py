"""rovbench: the 6-DOF benchmark ROV of Chin & Lau (2020) from Python.

The compiled extension ``rovbench._rovbench`` (python/rovbench_py.cc) holds everything; this
package re-exports it so that ``import rovbench`` is the one name users see, and pure-Python
helpers can live beside it later. Module layout, units and errors: docs/python.md.
"""

from ._rovbench import *  # noqa: F401,F403  (the public API is the extension's)
from ._rovbench import __doc__ as _extension_doc

__doc__ = (__doc__ or "") + "\n" + (_extension_doc or "")
