// The Python bindings of rovbench (pybind11): the extension module `rovbench._rovbench`, which the
// package python/rovbench/__init__.py re-exports as `rovbench`. Layout, units and conventions:
// docs/python.md.
//
// Conventions at this boundary, chosen once for every function:
// - Arrays are numpy float64. Time series have one row per sample (N x 12 states, N x n commands),
//   as the CSV files and the book's eout/bout have them; the C++ library stores them transposed
//   (12 x N). Matrices keep their mathematical shape (A is n x n, T is 6 x n).
// - Arrays handed out are copies marked read-only, so that `vehicle.added_mass[2, 2] = 1` raises
//   instead of silently editing a temporary; assign a whole array to change a property.
// - Runs return plain dicts of arrays and numbers: they pickle, so Dask or multiprocessing workers
//   can send them back. Vehicle and StateSpace pickle too.
// - rovbench::InputError is rovbench.InputError (a ValueError), rovbench::RunError is
//   rovbench.RunError (a RuntimeError); both carry the library's message unchanged.
// - Long runs (simulate, run_closed_loop, the experiments, fit_free_decay) release the GIL while the
//   C++ code runs, so Python threads run them in parallel.
// - The run functions fill the app layer's requests (rovbench/app/requests.h), as the command line
//   does: the bindings convert arguments, the app layer applies the rules.
//
// One file per area (bindings.h); the conversions they share are in convert.h.
#include "bindings.h"
#include "convert.h"
#include "rovbench/common/errors.h"

namespace py = pybind11;

namespace {

constexpr const char* kModuleDoc = R"doc(
rovbench: the 6-DOF benchmark ROV of Chin & Lau (2020) -- model, simulation, linear analysis,
controllers, identification and MATLAB interchange -- as a Python module over the C++ library.

SI units throughout (m, kg, s, rad, N, N m, V). State x = [x y z phi theta psi u v w p q r]:
NED position [m], zyx Euler angles [rad], body velocities [m/s, rad/s]. Time series have one row
per sample. Errors: rovbench.InputError (a ValueError: bad input, the message names the file, key
or argument) and rovbench.RunError (a RuntimeError: a run failed, the message names the time).
See docs/python.md.
)doc";

}  // namespace

PYBIND11_MODULE(_rovbench, m) {
  using namespace rovbench;
  m.doc() = kModuleDoc;
  // pybind11 2.10 (Debian 12) fills its table of numpy's C API in a function-local static whose
  // initialiser imports numpy. Two threads making their first array conversion at once then deadlock:
  // one waits on the static's guard holding the GIL, the other needs the GIL to finish the import
  // (fixed upstream in pybind11 2.12 by gil_safe_call_once_and_store). Filling the table here, at
  // import, on one thread and under the GIL, rules that out (test_threads_first_use.py).
  py::module_::import("numpy");
  (void)py::array_t<double>(0);
  // Subclasses of the built-in types Python code already catches: bad input is a ValueError, a
  // failed run a RuntimeError. The message is the library's, unchanged.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<RunError>(m, "RunError", PyExc_RuntimeError);
  m.attr("STATE_NAMES") = py::make_tuple("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r");
  python::BindVehicle(m);
  python::BindLinear(m);
  python::BindRuns(m);
  python::BindIdentification(m);
  python::BindMat(m);
  python::BindMonteCarlo(m);
  python::BindSuite(m);
  python::BindLearn(m);
}
