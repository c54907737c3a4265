// Conversions at the boundary of the Python module, shared by every area: numpy arrays to and from
// Eigen, the arguments the run functions share (a pose, a vehicle) and the results handed out as
// dicts. Conventions (docs/python.md):
// - Arrays are numpy float64. Time series have one row per sample (N x 12 states, N x n commands),
//   as the CSV files and the book's eout/bout have them; the C++ library stores them transposed
//   (12 x N). Matrices keep their mathematical shape (A is n x n, T is 6 x n).
// - Arrays handed out are copies marked read-only, so that `vehicle.added_mass[2, 2] = 1` raises
//   instead of silently editing a temporary; assign a whole array to change a property.
// - Runs return plain dicts of arrays and numbers: they pickle, so Dask or multiprocessing workers
//   can send them back.
#pragma once

// Every file of the module includes the same type casters (through this header), as pybind11 requires.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <complex>
#include <filesystem>
#include <string>
#include <vector>

#include "rovbench/app/requests.h"
#include "rovbench/model/types.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"
#include "rovbench/sim/simulator.h"

namespace rovbench::python {

namespace py = pybind11;

// ---- Arrays -------------------------------------------------------------------------------------

/// A numpy copy of `m` with the writeable flag cleared.
template <typename Derived>
py::array ReadOnly(const Eigen::MatrixBase<Derived>& m) {
  using namespace pybind11::literals;
  py::array a = py::cast(typename Derived::PlainObject(m));
  a.attr("setflags")("write"_a = false);
  return a;
}
py::array ReadOnly(const VecX& v);

/// A 1-D complex numpy array.
py::array ComplexArray(const std::vector<std::complex<double>>& z);

/// One row per sample: the C++ library's 12 x N becomes N x 12 (read-only).
py::array Rows(const MatX& columns);

std::string Str(const std::filesystem::path& p);

/// Throws InputError(`what`), which Python sees as rovbench.InputError.
[[noreturn]] void Bad(const std::string& what);

/// `v` if it has `n` entries, else InputError "WHAT: expected n values, got m".
VecX SizedVector(const VecX& v, Eigen::Index n, const std::string& what);

/// A 6x6 matrix, or 6 numbers for its diagonal (as in vehicle files).
Mat6 Mat6OrDiagonal(const MatX& m, const std::string& what);

// ---- Arguments ----------------------------------------------------------------------------------

/// A pose eta = [x y z phi theta psi] [m, rad] from 6 numbers or a {name: value} dict (others 0).
Vec6 PoseArg(const py::handle& o, const std::string& what);

/// The vehicle argument of the run functions as the app layer's request: a rovbench.Vehicle (given
/// whole, named "vehicle 'NAME'" in messages), a file path (YAML or MAT) or None (the built-in
/// benchmark ROV). TypeError for anything else.
VehicleRequest VehicleArg(const py::object& o);

/// Shows each message as a Python UserWarning (the vehicle warnings of the app layer). Call with
/// the GIL held; a warning that the filters turn into an error propagates.
void ShowWarnings(const std::vector<std::string>& warnings);

/// The model of the vehicle argument (BuildVehicle: validated, warnings shown).
Model ModelArg(const py::object& o);

/// How the Python module names a request's fields in messages: "FUNCTION: ARGUMENT" (e.g.
/// "simulate: initial_state"), the request as a whole being FUNCTION.
ArgNames PyNames(const std::string& function);

// ---- Results as dicts ---------------------------------------------------------------------------

/// {t (N,), states (N x 12), commands (N x n), steps, rhs_evaluations, wall_time_s}.
py::dict SimulationDict(const SimulationResult& r);

/// The inverse for writing: t (N), states (N x 12), commands (N x n); InputError naming the key.
SimulationResult SimulationFromDict(const py::dict& d);

/// ClosedLoopMetrics as `rovbench compare --format json` prints them (dof: {x .. psi: {...}}).
py::dict MetricsDict(const ClosedLoopMetrics& m);

}  // namespace rovbench::python
