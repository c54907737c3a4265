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
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "rovbench/analysis/frequency.h"
#include "rovbench/analysis/linearize.h"
#include "rovbench/analysis/properties.h"
#include "rovbench/analysis/state_space.h"
#include "rovbench/analysis/time_response.h"
#include "rovbench/control/allocation.h"
#include "rovbench/control/factory.h"
#include "rovbench/control/metrics.h"
#include "rovbench/control/reference.h"
#include "rovbench/identification/experiments.h"
#include "rovbench/identification/free_decay.h"
#include "rovbench/identification/least_squares.h"
#include "rovbench/identification/methods.h"
#include "rovbench/io/atomic_file.h"
#include "rovbench/io/mat_interchange.h"
#include "rovbench/io/results.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/io/uncertainty_yaml.h"
#include "rovbench/io/vehicle_yaml.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/errors.h"
#include "rovbench/model/reduced_models.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/simulator.h"
#include "rovbench/study/montecarlo.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace rovbench {
namespace {

namespace fs = std::filesystem;

// ---- Conversions --------------------------------------------------------------------------------

// A numpy copy of `m` with the writeable flag cleared.
template <typename Derived>
py::array ReadOnly(const Eigen::MatrixBase<Derived>& m) {
  py::array a = py::cast(typename Derived::PlainObject(m));
  a.attr("setflags")("write"_a = false);
  return a;
}
py::array ReadOnly(const VecX& v) { return ReadOnly<VecX>(v); }

py::array ComplexArray(const std::vector<std::complex<double>>& z) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(z.size()));
  auto w = a.mutable_unchecked<1>();
  for (size_t i = 0; i < z.size(); ++i) w(static_cast<py::ssize_t>(i)) = z[i];
  return a;
}

// One row per sample: the C++ library's 12 x N becomes N x 12.
py::array Rows(const MatX& columns) { return ReadOnly(MatX(columns.transpose())); }

std::string Str(const fs::path& p) { return p.string(); }

[[noreturn]] void Bad(const std::string& what) { throw InputError(what); }

VecX SizedVector(const VecX& v, Eigen::Index n, const std::string& what) {
  if (v.size() != n) Bad(fmt::format("{}: expected {} values, got {}", what, n, v.size()));
  return v;
}

// A 6x6 matrix, or 6 numbers for its diagonal (as in vehicle files).
Mat6 Mat6OrDiagonal(const MatX& m, const std::string& what) {
  if (m.rows() == 6 && m.cols() == 6) return m;
  if ((m.rows() == 1 || m.cols() == 1) && m.size() == 6)
    return Vec6(Eigen::Map<const Vec6>(m.data())).asDiagonal();
  Bad(fmt::format("{}: expected a 6x6 matrix or 6 diagonal entries, got {}x{}", what, m.rows(), m.cols()));
}

// A pose eta = [x y z phi theta psi] from 6 numbers or a {name: value} dict (others 0).
Vec6 PoseArg(const py::handle& o, const std::string& what) {
  Vec6 pose = Vec6::Zero();
  if (py::isinstance<py::dict>(o)) {
    for (const auto& [key, value] : o.cast<py::dict>()) {
      const std::string name = py::str(key);
      int index = -1;
      for (int i = 0; i < 6; ++i) {
        if (name == kStateNames[i]) index = i;
      }
      if (index < 0)
        Bad(fmt::format("{}: unknown pose entry '{}' (expected x, y, z, phi, theta, psi)", what, name));
      pose(index) = value.cast<double>();
    }
    return pose;
  }
  return SizedVector(o.cast<VecX>(), 6, what + " (x, y, z, phi, theta, psi)");
}

// The vehicle argument of the run functions: a Vehicle, a file path (YAML or MAT) or None (the
// built-in benchmark ROV). `source` names it in messages.
Vehicle VehicleArg(const py::object& o, std::string* source) {
  if (o.is_none()) {
    *source = "built-in vehicle";
    return BenchmarkVehicle();
  }
  if (py::isinstance<Vehicle>(o)) {
    const Vehicle v = o.cast<Vehicle>();
    *source = fmt::format("vehicle '{}'", v.name);
    return v;
  }
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    *source = Str(o.cast<fs::path>());
    return LoadVehicle(*source);
  }
  throw py::type_error("vehicle: expected a rovbench.Vehicle, a vehicle file path (.yaml or .mat) or None");
}

// ---- Results as dicts ---------------------------------------------------------------------------

py::dict SimulationDict(const SimulationResult& r) {
  py::dict d;
  d["t"] = ReadOnly(r.t);
  d["states"] = Rows(r.states);
  d["commands"] = Rows(r.commands);
  d["steps"] = r.steps;
  d["rhs_evaluations"] = r.rhs_evaluations;
  d["wall_time_s"] = r.wall_time_s;
  return d;
}

// The inverse for writing: t (N), states (N x 12), commands (N x n).
SimulationResult SimulationFromDict(const py::dict& d) {
  for (const char* key : {"t", "states", "commands"}) {
    if (!d.contains(key)) Bad(fmt::format("result: missing key '{}' (expected t, states, commands)", key));
  }
  SimulationResult r;
  r.t = d["t"].cast<VecX>();
  const MatX states = d["states"].cast<MatX>();
  const MatX commands = d["commands"].cast<MatX>();
  if (states.rows() != r.t.size() || states.cols() != 12) {
    Bad(fmt::format("result: 'states' is {}x{}, expected {}x12 (one row per sample)", states.rows(),
                    states.cols(), r.t.size()));
  }
  if (commands.rows() != r.t.size()) {
    Bad(fmt::format("result: 'commands' has {} rows, expected {} (one per sample)", commands.rows(),
                    r.t.size()));
  }
  r.states = states.transpose();
  r.commands = commands.transpose();
  return r;
}

py::dict MetricsDict(const ClosedLoopMetrics& m) {
  py::dict d;
  d["position_error_2norm"] = m.position_error_2norm;
  d["position_iae"] = m.position_iae;
  d["position_error_final"] = m.position_error_final;
  d["effort_abs"] = m.effort_abs;
  d["effort_sq"] = m.effort_sq;
  d["time_saturated_s"] = m.time_saturated_s;
  d["max_abs_roll"] = m.max_abs_roll;
  d["max_abs_pitch"] = m.max_abs_pitch;
  py::dict dofs;
  for (int i = 0; i < 6; ++i) {
    const DofMetrics& x = m.dof[static_cast<size_t>(i)];
    py::dict dj;
    dj["iae"] = x.iae;
    dj["ise"] = x.ise;
    dj["itae"] = x.itae;
    dj["error_2norm"] = x.error_2norm;
    dj["steady_state_error"] = x.steady_state_error;
    dj["has_step"] = x.has_step;
    dj["overshoot_pct"] = x.overshoot_pct;
    dj["settling_time_s"] = x.settling_time_s;
    dofs[kStateNames[i]] = dj;
  }
  d["dof"] = dofs;
  return d;
}

py::dict LeastSquaresDict(const LeastSquaresFit& f) {
  py::dict d;
  d["theta"] = ReadOnly(f.theta);
  d["covariance"] = ReadOnly(f.covariance);
  d["std_dev"] = ReadOnly(f.std_dev);
  d["residuals"] = ReadOnly(f.residuals);
  d["rss"] = f.rss;
  d["sigma2"] = f.sigma2;
  d["r_squared"] = f.r_squared;
  d["r_squared_origin"] = f.r_squared_origin;
  d["rows"] = f.rows;
  d["params"] = f.params;
  return d;
}

py::dict DragDict(const DragFit& f) {
  py::dict d;
  d["quadratic"] = f.quadratic;
  d["linear"] = f.linear;
  d["quadratic_sd"] = f.quadratic_sd;
  d["linear_sd"] = f.linear_sd;
  d["r_squared"] = f.r_squared;
  d["r_squared_origin"] = f.r_squared_origin;
  d["fit"] = LeastSquaresDict(f.fit);
  return d;
}

py::dict ExperimentDict(const Experiment& e) {
  py::dict channels, units;
  for (int c = 0; c < e.data.channel_count(); ++c) {
    channels[py::str(e.data.channels[static_cast<size_t>(c)])] =
        ReadOnly(VecX(e.data.values.row(c).transpose()));
    units[py::str(e.data.channels[static_cast<size_t>(c)])] = e.data.units[static_cast<size_t>(c)];
  }
  py::dict d;
  d["name"] = e.name;
  d["t"] = ReadOnly(e.data.t);
  d["commands"] = Rows(e.data.commands);
  d["channels"] = channels;
  d["units"] = units;
  d["truth"] = SimulationDict(e.truth);
  return d;
}

// ---- StateSpace helpers -------------------------------------------------------------------------

std::vector<std::string> DefaultNames(const char* prefix, Eigen::Index n) {
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < n; ++i) names.push_back(fmt::format("{}{}", prefix, i + 1));
  return names;
}

py::dict RankDict(const RankResult& r) {
  py::dict d;
  d["rank"] = r.rank;
  d["full"] = r.full;
  d["tolerance"] = r.tolerance;
  d["singular_values"] = ReadOnly(r.singular_values);
  return d;
}

// ---- Docstrings ---------------------------------------------------------------------------------

constexpr const char* kModuleDoc = R"doc(
rovbench: the 6-DOF benchmark ROV of Chin & Lau (2020) -- model, simulation, linear analysis,
controllers, identification and MATLAB interchange -- as a Python module over the C++ library.

SI units throughout (m, kg, s, rad, N, N m, V). State x = [x y z phi theta psi u v w p q r]:
NED position [m], zyx Euler angles [rad], body velocities [m/s, rad/s]. Time series have one row
per sample. Errors: rovbench.InputError (a ValueError: bad input, the message names the file, key
or argument) and rovbench.RunError (a RuntimeError: a run failed, the message names the time).
See docs/python.md.
)doc";

constexpr const char* kSimulateDoc = R"doc(
Open-loop run of the full nonlinear 6-DOF model (Eqs. 1.43-1.45), what `rovbench simulate` does.

Arguments (all optional; keywords override the scenario file, as the CLI's flags do):
  vehicle          rovbench.Vehicle, a vehicle file path (.yaml or .mat), or None (benchmark ROV)
  voltages         constant thruster commands [V], one per thruster (default: the scenario's inputs, else 0)
  input_times, input_commands
                   a schedule instead: times [s] (K, strictly increasing) and commands [V] (K x n)
  interpolation    'previous' (steps, default) or 'linear', for the schedule
  duration_s       simulated time [s] (300)
  sample_time_s    spacing of the result rows [s] (0.1); samples are exact, not solver steps
  solver           'dopri5' (adaptive Dormand-Prince 5(4), the book's ode45) or 'rk4'
  rtol, atol       dopri5 tolerances (1e-3, 1e-6)
  step_s           rk4 step [s] (0.01)
  initial_state    12 values [m, rad, m/s, rad/s] (rest at the origin)
  current_ned_m_s  constant ocean current in NED [m/s] (3)
  scenario         a scenario file (YAML, docs/file-formats.md)

Returns a dict: t (N,) [s], states (N x 12), commands (N x n) saturated [V], steps,
rhs_evaluations, wall_time_s. Commands pass the per-thruster saturation and the gain f_T.
Releases the GIL while integrating. RunError naming the time for a non-finite state or the Euler
singularity (theta within 0.01 rad of +-90 deg).
)doc";

constexpr const char* kClosedLoopDoc = R"doc(
One closed-loop run (book Chapter 4), what `rovbench control` does: the controller sampled every
control period on the measured state, thrust allocation, saturation, zero-order hold, the plant
integrated by RK4.

Arguments (all optional; keywords override the scenario file):
  controller        a type ('pid-p', 'pd-gravity', 'backstepping', 'backstepping-book', 'mpc',
                    'mpc-central', 'fuzzy': controller_types()) or a label of the scenario's controllers
  preset            a gain preset of the type (controller_presets(type)); '' for the default
  gains             {gain name: value or 6 values} replacing the preset's (controller_gain_names(type))
  label             the run's name ('' : type, or type:preset)
  vehicle           rovbench.Vehicle, a file path, or None (benchmark ROV)
  scenario          a closed-loop scenario file (YAML)
  target            set-point pose: 6 numbers [m, rad] or a dict like {'x': 2, 'y': 2} (default x = y = 2 m)
  decoupled         reach the target by the decoupled manoeuvre of Fig. 1.3
  waypoints         [{'pose': ..., 'hold_s': s}, ...] from the initial pose (instead of a set-point)
  path_limits       {'speed_m_s', 'acceleration_m_s2', 'angular_rate_rad_s', 'angular_accel_rad_s2'}
  duration_s        simulated time [s] (300)
  control_period_s  controller sample time [s] (0.01)
  plant_substeps    RK4 steps of the plant per control period (1)
  initial_state     12 values (rest at the origin)
  current_ned_m_s   ocean current in NED [m/s] (3)
  allocation        'pseudoinverse' (default), 'weighted' or 'constrained'
  allocation_weights  n positive weights for 'weighted'
  noise_std, noise_seed  measurement noise standard deviations (12) and the generator's seed

Returns a dict: label, t (N,) [s], states (N x 12) true state, commands (N x n) [V] held over
[t_k, t_k+1), reference (N x 6) eta_d, tau_demand and tau_unmet (N x 6) [N, N m],
saturated_samples, control_period_s, wall_time_s, diagnostics (the controller's own report) and
metrics (closed_loop_metrics' dict). Releases the GIL while running.
)doc";

constexpr const char* kMetricsDoc = R"doc(
Performance metrics of a closed-loop run (control/metrics.h), from its log:
  t (N,) [s], states (N x 12), commands (N x n) [V], reference (N x 6) eta_d [m, rad],
  control_period_s [s], saturated_samples (samples with a command on a limit).
Returns a dict as `rovbench compare --format json` prints it: position_error_2norm [m s^0.5],
position_iae [m s], position_error_final [m], effort_abs [V s], effort_sq [V^2 s],
time_saturated_s [s], max_abs_roll, max_abs_pitch [rad], and dof: {x, y, z, phi, theta, psi:
{iae, ise, itae, error_2norm, steady_state_error, has_step, overshoot_pct, settling_time_s}};
errors are eta_d - eta with angles wrapped; settling is inf when the run ends outside the 2 % band.
)doc";

// ---- Module -------------------------------------------------------------------------------------

void BindVehicle(py::module_& m) {
  py::class_<Vehicle> cls(m, "Vehicle", R"doc(
A complete vehicle (model/vehicle.h): every physical parameter of a 6-DOF ROV, SI units, matrices
6x6 in the order [u v w p q r]. Vehicle() is empty (every number zero); start from
Vehicle.benchmark() or Vehicle.load(path). Array properties return read-only copies: to change
one, assign a whole new array (e.g. a = v.added_mass.copy(); a[2, 2] = 130; v.added_mass = a).
)doc");
  cls.def(py::init<>())
      .def_static(
          "benchmark", &BenchmarkVehicle,
          "The built-in benchmark ROV of Table 3.11 and Eq. 3.8 (MODEL_NOTES.md): 75 kg, W = B = 735.75 N.")
      .def_static(
          "load", [](const fs::path& path) { return LoadVehicle(Str(path)); }, "path"_a,
          "Reads a vehicle file: YAML (a vehicle or a vehicle patch, docs/file-formats.md) or a MAT file "
          "(.mat: the book's variable names, see read_vehicle_mat). InputError naming the file, line and "
          "key.")
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& source) { return VehicleFromYaml(text, source); },
          "text"_a, "source"_a = "<string>",
          "Parses vehicle YAML text; errors name `source`, the line and the key.")
      .def("to_yaml", &VehicleToYaml,
           "YAML text that reads back to an identical vehicle (shortest round-trip decimals).")
      .def(
          "save",
          [](const Vehicle& v, const fs::path& path) {
            const std::string p = Str(path);
            const std::string ext = path.extension().string();
            if (HasMatExtension(p)) {
              WriteVehicleMat(v, p);
            } else if (ext == ".yaml" || ext == ".yml") {
              ValidateVehicle(v, p);
              const std::string text = VehicleToYaml(v);
              WriteFileAtomically(p, [&](const std::string& tmp) {
                std::FILE* f = std::fopen(tmp.c_str(), "wb");
                const bool ok = f != nullptr && std::fwrite(text.data(), 1, text.size(), f) == text.size();
                if (f != nullptr && std::fclose(f) != 0) Bad(fmt::format("{}: cannot write", p));
                if (!ok) Bad(fmt::format("{}: cannot write", p));
              });
            } else {
              Bad(fmt::format("{}: unknown vehicle format '{}' (expected .yaml, .yml or .mat)", p,
                              ext.empty() ? std::string("no extension") : ext));
            }
          },
          "path"_a,
          "Writes the vehicle (validated first) as YAML (.yaml, .yml) or MAT (.mat, write_vehicle_mat), "
          "atomically.")
      .def(
          "validate", [](const Vehicle& v, const std::string& source) { ValidateVehicle(v, source); },
          "source"_a = "vehicle",
          "InputError naming `source` and the field if the vehicle is inconsistent (M not positive definite, "
          "...).")
      .def("rigid_body_mass", &RigidBodyMass,
           "M_RB of Eq. 1.3 (Fossen 2011 Eq. 3.44), 6x6 [kg, kg m, kg m^2].")
      .def(
          "mass_matrix", [](const Vehicle& v) { return Mat6(RigidBodyMass(v) + v.added_mass); },
          "M = M_RB + M_A (Eq. 1.29), 6x6.")
      .def_property_readonly("thruster_count", &Vehicle::thruster_count, "n, the number of thrusters.")
      .def_readwrite("name", &Vehicle::name, "Vehicle name.")
      .def_readwrite("mass_kg", &Vehicle::mass_kg, "m: rigid-body mass [kg].")
      .def_readwrite("gravity_m_s2", &Vehicle::gravity_m_s2, "g [m/s^2].")
      .def_readwrite("weight_N", &Vehicle::weight_N, "W = m g [N].")
      .def_readwrite("buoyancy_N", &Vehicle::buoyancy_N, "B = rho g V [N].")
      .def_readwrite("thruster_gain", &Vehicle::thruster_gain,
                     "f_T: thrust per command volt [N/V] (Sect. 1.3).")
      .def_property(
          "inertia_kg_m2", [](const Vehicle& v) { return ReadOnly(v.inertia_kg_m2); },
          [](Vehicle& v, const MatX& x) {
            if (x.rows() != 3 || x.cols() != 3)
              Bad(fmt::format("inertia_kg_m2: expected 3x3, got {}x{}", x.rows(), x.cols()));
            v.inertia_kg_m2 = x;
          },
          "I_O: inertia tensor about the body origin as it stands in M_RB, [[Ix, -Ixy, -Ixz], ...] [kg m^2] "
          "(3x3).")
      .def_property(
          "r_g_m", [](const Vehicle& v) { return ReadOnly(v.r_g_m); },
          [](Vehicle& v, const VecX& x) { v.r_g_m = SizedVector(x, 3, "r_g_m"); },
          "r_G: centre of gravity in body axes [m] (3).")
      .def_property(
          "r_b_m", [](const Vehicle& v) { return ReadOnly(v.r_b_m); },
          [](Vehicle& v, const VecX& x) { v.r_b_m = SizedVector(x, 3, "r_b_m"); },
          "r_B: centre of buoyancy in body axes [m] (3); the benchmark's is (0, 0, -0.397).")
      .def_property(
          "added_mass", [](const Vehicle& v) { return ReadOnly(v.added_mass); },
          [](Vehicle& v, const MatX& x) { v.added_mass = Mat6OrDiagonal(x, "added_mass"); },
          "M_A = -[X_udot ...], positive magnitudes [kg, kg m, kg m^2] (6x6; assign 6 numbers for a "
          "diagonal).")
      .def_property(
          "linear_damping", [](const Vehicle& v) { return ReadOnly(v.linear_damping); },
          [](Vehicle& v, const MatX& x) { v.linear_damping = Mat6OrDiagonal(x, "linear_damping"); },
          "D_L = -diag(X_u, ...) [N s/m, N m s/rad] (6x6).")
      .def_property(
          "quadratic_damping", [](const Vehicle& v) { return ReadOnly(v.quadratic_damping); },
          [](Vehicle& v, const MatX& x) { v.quadratic_damping = Mat6OrDiagonal(x, "quadratic_damping"); },
          "D_Q, with D(nu) = D_L + D_Q diag(|nu|) [N s^2/m^2, N m s^2/rad^2] (6x6).")
      .def_property(
          "thruster_matrix", [](const Vehicle& v) { return ReadOnly(MatX(v.thruster_matrix)); },
          [](Vehicle& v, const MatX& x) {
            if (x.rows() != 6 || x.cols() < 1)
              Bad(fmt::format("thruster_matrix: expected 6 x n (n >= 1), got {}x{}", x.rows(), x.cols()));
            v.thruster_matrix = x;
          },
          "T (6 x n): tau = T u, one column per thruster (Eq. 3.8 for the benchmark).")
      .def_property(
          "command_min_V", [](const Vehicle& v) { return ReadOnly(v.command_min_V); },
          [](Vehicle& v, const VecX& x) { v.command_min_V = x; },
          "Lower command limit of each thruster [V] (n).")
      .def_property(
          "command_max_V", [](const Vehicle& v) { return ReadOnly(v.command_max_V); },
          [](Vehicle& v, const VecX& x) { v.command_max_V = x; },
          "Upper command limit of each thruster [V] (n).")
      .def(
          "copy", [](const Vehicle& v) { return v; }, "A deep copy.")
      .def("__copy__", [](const Vehicle& v) { return v; })
      .def(
          "__deepcopy__", [](const Vehicle& v, const py::dict&) { return v; }, "memo"_a)
      .def(
          "__eq__",
          [](const Vehicle& a, const Vehicle& b) {
            // Exact: a MAT or YAML round trip must give the same doubles, not nearly the same.
            return a.name == b.name && a.mass_kg == b.mass_kg && a.gravity_m_s2 == b.gravity_m_s2 &&
                   a.weight_N == b.weight_N && a.buoyancy_N == b.buoyancy_N &&
                   a.inertia_kg_m2 == b.inertia_kg_m2 && a.r_g_m == b.r_g_m && a.r_b_m == b.r_b_m &&
                   a.added_mass == b.added_mass && a.linear_damping == b.linear_damping &&
                   a.quadratic_damping == b.quadratic_damping &&
                   a.thruster_matrix.cols() == b.thruster_matrix.cols() &&
                   a.thruster_matrix == b.thruster_matrix && a.thruster_gain == b.thruster_gain &&
                   a.command_min_V.size() == b.command_min_V.size() && a.command_min_V == b.command_min_V &&
                   a.command_max_V.size() == b.command_max_V.size() && a.command_max_V == b.command_max_V;
          },
          py::is_operator(), "Exact equality of every field.")
      .def("__repr__",
           [](const Vehicle& v) {
             return fmt::format("<rovbench.Vehicle '{}': {:g} kg, {} thrusters>", v.name, v.mass_kg,
                                v.thruster_count());
           })
      .def(py::pickle(
          [](const Vehicle& v) {
            return py::make_tuple(v.name, v.mass_kg, v.gravity_m_s2, v.weight_N, v.buoyancy_N,
                                  MatX(v.inertia_kg_m2), VecX(v.r_g_m), VecX(v.r_b_m), MatX(v.added_mass),
                                  MatX(v.linear_damping), MatX(v.quadratic_damping), MatX(v.thruster_matrix),
                                  v.thruster_gain, v.command_min_V, v.command_max_V);
          },
          [](const py::tuple& t) {
            if (t.size() != 15) throw std::runtime_error("Vehicle: bad pickle state");
            Vehicle v;
            v.name = t[0].cast<std::string>();
            v.mass_kg = t[1].cast<double>();
            v.gravity_m_s2 = t[2].cast<double>();
            v.weight_N = t[3].cast<double>();
            v.buoyancy_N = t[4].cast<double>();
            v.inertia_kg_m2 = t[5].cast<MatX>();
            v.r_g_m = t[6].cast<VecX>();
            v.r_b_m = t[7].cast<VecX>();
            v.added_mass = t[8].cast<MatX>();
            v.linear_damping = t[9].cast<MatX>();
            v.quadratic_damping = t[10].cast<MatX>();
            v.thruster_matrix = t[11].cast<MatX>();
            v.thruster_gain = t[12].cast<double>();
            v.command_min_V = t[13].cast<VecX>();
            v.command_max_V = t[14].cast<VecX>();
            return v;
          }));
}

StateSpace MakeStateSpace(const MatX& A, const MatX& B, const std::optional<MatX>& C,
                          const std::optional<MatX>& D, const std::optional<std::vector<std::string>>& states,
                          const std::optional<std::vector<std::string>>& inputs,
                          const std::optional<std::vector<std::string>>& outputs, double sample_time_s) {
  StateSpace ss;
  ss.A = A;
  ss.B = B;
  ss.C = C ? *C : MatX(MatX::Identity(A.rows(), A.rows()));
  ss.D = D ? *D : MatX(MatX::Zero(ss.C.rows(), B.cols()));
  ss.states = states ? *states : DefaultNames("x", A.rows());
  ss.inputs = inputs ? *inputs : DefaultNames("u", B.cols());
  ss.outputs = outputs ? *outputs : DefaultNames("y", ss.C.rows());
  ss.sample_time_s = sample_time_s;
  ValidateStateSpace(ss, "StateSpace");
  return ss;
}

void BindStateSpace(py::module_& m) {
  py::class_<StateSpace> cls(m, "StateSpace", R"doc(
A linear time-invariant model x_dot = A x + B u, y = C x + D u (discrete x[k+1] = A x[k] + B u[k]
when sample_time_s > 0) with named states, inputs and outputs (analysis/state_space.h).
StateSpace(A, B, C=I, D=0, states=x1.., inputs=u1.., outputs=y1.., sample_time_s=0).
)doc");
  cls.def(py::init(&MakeStateSpace), "A"_a, "B"_a, "C"_a = py::none(), "D"_a = py::none(),
          "states"_a = py::none(), "inputs"_a = py::none(), "outputs"_a = py::none(), "sample_time_s"_a = 0.0)
      .def_property_readonly(
          "A", [](const StateSpace& s) { return ReadOnly(s.A); }, "State matrix (n x n).")
      .def_property_readonly(
          "B", [](const StateSpace& s) { return ReadOnly(s.B); }, "Input matrix (n x m).")
      .def_property_readonly(
          "C", [](const StateSpace& s) { return ReadOnly(s.C); }, "Output matrix (p x n).")
      .def_property_readonly(
          "D", [](const StateSpace& s) { return ReadOnly(s.D); }, "Feedthrough (p x m).")
      .def_readonly("states", &StateSpace::states, "State names (n).")
      .def_readonly("inputs", &StateSpace::inputs, "Input names (m), e.g. u1..u6 for thruster commands [V].")
      .def_readonly("outputs", &StateSpace::outputs, "Output names (p).")
      .def_readonly("sample_time_s", &StateSpace::sample_time_s,
                    "0: continuous time; > 0: discrete, period [s].")
      .def_property_readonly("state_count", &StateSpace::state_count)
      .def_property_readonly("input_count", &StateSpace::input_count)
      .def_property_readonly("output_count", &StateSpace::output_count)
      .def(
          "poles",
          [](const StateSpace& s) {
            std::vector<std::complex<double>> z;
            for (const Mode& mode : AnalyzeModes(s.A).modes) z.push_back(mode.eigenvalue);
            return ComplexArray(z);
          },
          "Eigenvalues of A [1/s] (complex, sorted by real part, then imaginary part).")
      .def(
          "modes",
          [](const StateSpace& s, double tol) {
            const ModalAnalysis a = AnalyzeModes(s.A, tol);
            py::list modes;
            for (const Mode& mode : a.modes) {
              modes.append(py::dict("eigenvalue"_a = mode.eigenvalue,
                                    "natural_frequency_rad_s"_a = mode.natural_frequency_rad_s,
                                    "damping_ratio"_a = mode.damping_ratio,
                                    "time_constant_s"_a = mode.time_constant_s));
            }
            return py::dict("modes"_a = modes, "stability"_a = StabilityName(a.stability),
                            "verdict"_a = a.verdict);
          },
          "tol"_a = 1e-9,
          "Modal analysis (the book's eig, Sect. 4.1): {'modes': [{eigenvalue, natural_frequency_rad_s, "
          "damping_ratio, time_constant_s}], 'stability': 'asymptotically stable' | 'marginally stable' | "
          "'unstable', 'verdict': one sentence}. An eigenvalue within tol (relative) of the imaginary axis "
          "is on it.")
      .def(
          "transmission_zeros", [](const StateSpace& s) { return ComplexArray(TransmissionZeros(s)); },
          "Transmission zeros (MATLAB's tzero; SLICOT AB08ND), complex.")
      .def(
          "controllability",
          [](const StateSpace& s, double tol) { return RankDict(ControllabilityRank(s.A, s.B, tol)); },
          "tol"_a = 1e-10,
          "Rank of [B AB ... A^(n-1)B] by SVD with relative tolerance tol: {rank, full (= n), tolerance, "
          "singular_values}. Controllable when rank == full.")
      .def(
          "observability",
          [](const StateSpace& s, double tol) { return RankDict(ObservabilityRank(s.A, s.C, tol)); },
          "tol"_a = 1e-10, "Rank of [C; CA; ...; CA^(n-1)], as controllability().")
      .def(
          "pbh_test",
          [](const StateSpace& s, double tol) {
            py::list out;
            for (const PbhResult& r : PbhTest(s.A, s.B, s.C, tol)) {
              out.append(py::dict("eigenvalue"_a = r.eigenvalue,
                                  "controllability_rank"_a = r.controllability_rank,
                                  "observability_rank"_a = r.observability_rank,
                                  "controllable"_a = r.controllable, "observable"_a = r.observable));
            }
            return out;
          },
          "tol"_a = 1e-10, "Popov-Belevitch-Hautus test at every eigenvalue of A: a list of dicts.")
      .def(
          "condition_number", [](const StateSpace& s) { return ConditionNumber(s.A); },
          "2-norm condition number of A (inf when singular; MODEL_NOTES item 9).")
      .def(
          "frequency_response",
          [](const StateSpace& s, const VecX& w) {
            ValidateFrequencyGrid(w, "frequency_response: w_rad_s");
            const std::vector<MatXc> g = FrequencyResponse(s, w);
            py::array_t<std::complex<double>> a({static_cast<py::ssize_t>(g.size()),
                                                 static_cast<py::ssize_t>(s.output_count()),
                                                 static_cast<py::ssize_t>(s.input_count())});
            auto out = a.mutable_unchecked<3>();
            for (size_t k = 0; k < g.size(); ++k) {
              for (Eigen::Index i = 0; i < g[k].rows(); ++i) {
                for (Eigen::Index j = 0; j < g[k].cols(); ++j)
                  out(static_cast<py::ssize_t>(k), i, j) = g[k](i, j);
              }
            }
            return a;
          },
          "w_rad_s"_a,
          "G(jw) = C (jwI - A)^-1 B + D at each frequency [rad/s] (positive, increasing): complex array N x "
          "p x m. Continuous-time models; RunError for a frequency on a pole.")
      .def(
          "singular_values",
          [](const StateSpace& s, const VecX& w) {
            ValidateFrequencyGrid(w, "singular_values: w_rad_s");
            const SigmaResult r = SingularValuesOverFrequency(s, w);
            return py::dict("w_rad_s"_a = ReadOnly(r.w_rad_s), "singular_values"_a = Rows(r.singular_values),
                            "condition_number"_a = ReadOnly(r.condition_number));
          },
          "w_rad_s"_a,
          "Singular values of G(jw) (N x min(p, m), descending in each row) and their ratio max/min over "
          "frequency (Fig. 4.18).")
      .def(
          "transfer_function",
          [](const StateSpace& s) {
            const TransferFunction tf = ToTransferFunction(s);
            const auto n1 = static_cast<py::ssize_t>(tf.den.size());
            py::array_t<double> num(
                {static_cast<py::ssize_t>(s.output_count()), static_cast<py::ssize_t>(s.input_count()), n1});
            auto out = num.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < s.output_count(); ++i) {
              for (py::ssize_t j = 0; j < s.input_count(); ++j) {
                for (py::ssize_t k = 0; k < n1; ++k)
                  out(i, j, k) = tf.num[static_cast<size_t>(i)][static_cast<size_t>(j)](k);
              }
            }
            return py::dict("num"_a = num, "den"_a = ReadOnly(tf.den));
          },
          "As MATLAB's ss2tf: {'num': p x m x (n+1), 'den': n+1}, highest power first, G_ij(s) = num[i, "
          "j](s) / den(s).")
      .def(
          "discretize", [](const StateSpace& s, double Ts) { return DiscretizeZoh(s, Ts); },
          "sample_time_s"_a, "Zero-order-hold discretisation with period Ts [s].")
      .def(
          "minimal_realization", [](const StateSpace& s, double tol) { return MinimalRealization(s, tol); },
          "tol"_a = 0.0, "Uncontrollable and unobservable modes removed (SLICOT TB01PD; tol 0: sqrt(eps)).")
      .def(
          "response",
          [](const StateSpace& s, const VecX& t, const VecX& u, const std::optional<VecX>& x0,
             const std::optional<VecX>& affine) {
            const VecX x =
                x0 ? SizedVector(*x0, s.state_count(), "response: x0") : VecX(VecX::Zero(s.state_count()));
            const VecX c = affine ? SizedVector(*affine, s.state_count(), "response: affine")
                                  : VecX(VecX::Zero(s.state_count()));
            return Rows(LinearStateResponse(s, x, SizedVector(u, s.input_count(), "response: u"), c, t));
          },
          "t"_a, "u"_a, "x0"_a = py::none(), "affine"_a = py::none(),
          "Exact state response of x_dot = A x + B u + affine to a constant input u from x0 (default 0) at "
          "the times t [s]: N x n (matrix exponential, no integration error).")
      .def(
          "save_mat", [](const StateSpace& s, const fs::path& path) { WriteStateSpaceMat(s, Str(path)); },
          "path"_a, "Writes A, B, C, D, Ts and StateName/InputName/OutputName (write_state_space_mat).")
      .def_static(
          "load_mat", [](const fs::path& path) { return ReadStateSpaceMat(Str(path)); }, "path"_a,
          "Reads a MAT file with A, B, C, D (read_state_space_mat).")
      .def("__repr__",
           [](const StateSpace& s) {
             return fmt::format(
                 "<rovbench.StateSpace: {} states, {} inputs, {} outputs, {}>", s.state_count(),
                 s.input_count(), s.output_count(),
                 s.sample_time_s > 0 ? fmt::format("Ts = {:g} s", s.sample_time_s) : "continuous");
           })
      .def(py::pickle(
          [](const StateSpace& s) {
            return py::make_tuple(s.A, s.B, s.C, s.D, s.states, s.inputs, s.outputs, s.sample_time_s);
          },
          [](const py::tuple& t) {
            if (t.size() != 8) throw std::runtime_error("StateSpace: bad pickle state");
            return MakeStateSpace(t[0].cast<MatX>(), t[1].cast<MatX>(), t[2].cast<MatX>(), t[3].cast<MatX>(),
                                  t[4].cast<std::vector<std::string>>(),
                                  t[5].cast<std::vector<std::string>>(),
                                  t[6].cast<std::vector<std::string>>(), t[7].cast<double>());
          }));
}

py::dict Simulate(const py::object& vehicle_arg, const std::optional<VecX>& voltages,
                  const std::optional<VecX>& input_times, const std::optional<MatX>& input_commands,
                  const std::string& interpolation, const std::optional<double>& duration_s,
                  const std::optional<double>& sample_time_s, const std::optional<std::string>& solver,
                  const std::optional<double>& rtol, const std::optional<double>& atol,
                  const std::optional<double>& step_s, const std::optional<VecX>& initial_state,
                  const std::optional<VecX>& current_ned_m_s, const std::optional<fs::path>& scenario) {
  std::string source;
  const Vehicle vehicle = VehicleArg(vehicle_arg, &source);
  const Model model = MakeModel(vehicle, source);
  const int n = vehicle.thruster_count();
  Scenario sc = scenario ? LoadScenario(Str(*scenario), n) : Scenario{};
  if (voltages && input_times) Bad("simulate: give voltages or input_times/input_commands, not both");
  if (voltages)
    sc.inputs = InputSchedule::Constant(SizedVector(*voltages, n, "simulate: voltages (one per thruster)"));
  if (input_times || input_commands) {
    if (!input_times || !input_commands) Bad("simulate: input_times and input_commands go together");
    if (input_commands->rows() != input_times->size() || input_commands->cols() != n) {
      Bad(fmt::format(
          "simulate: input_commands is {}x{}, expected {}x{} (one row per time, one column per thruster)",
          input_commands->rows(), input_commands->cols(), input_times->size(), n));
    }
    InputSchedule s;
    for (Eigen::Index k = 0; k < input_times->size(); ++k) {
      s.times_s.push_back((*input_times)(k));
      s.commands_V.push_back(input_commands->row(k).transpose());
    }
    if (interpolation == "linear") {
      s.interpolation = InputSchedule::Interpolation::Linear;
    } else if (interpolation != "previous") {
      Bad(fmt::format("simulate: interpolation '{}' (expected 'previous' or 'linear')", interpolation));
    }
    sc.inputs = s;
  }
  if (sc.inputs.times_s.empty()) sc.inputs = InputSchedule::Constant(VecX::Zero(n));
  if (initial_state) sc.initial_state = SizedVector(*initial_state, 12, "simulate: initial_state");
  if (current_ned_m_s)
    sc.environment.current_ned_m_s = SizedVector(*current_ned_m_s, 3, "simulate: current_ned_m_s");
  if (duration_s) sc.duration_s = *duration_s;
  if (sample_time_s) sc.sample_time_s = *sample_time_s;
  if (solver) {
    if (*solver == "rk4") {
      sc.solver.kind = SolverKind::Rk4;
    } else if (*solver == "dopri5") {
      sc.solver.kind = SolverKind::Dopri5;
    } else {
      Bad(fmt::format("simulate: solver '{}' (expected 'dopri5' or 'rk4')", *solver));
    }
  }
  if (rtol) sc.solver.rtol = *rtol;
  if (atol) sc.solver.atol = *atol;
  if (step_s) sc.solver.rk4_step_s = *step_s;
  ValidateScenario(sc, n, scenario ? Str(*scenario) : "simulate");
  SimulationResult r;
  {
    py::gil_scoped_release release;
    r = rovbench::Simulate(model, sc);
  }
  return SimulationDict(r);
}

py::dict RunClosedLoopPy(const std::string& controller, const std::string& preset,
                         const std::optional<py::dict>& gains, const std::string& label,
                         const py::object& vehicle_arg, const std::optional<fs::path>& scenario,
                         const py::object& target, bool decoupled, const std::optional<py::list>& waypoints,
                         const std::optional<py::dict>& path_limits, const std::optional<double>& duration_s,
                         const std::optional<double>& control_period_s,
                         const std::optional<int>& plant_substeps, const std::optional<VecX>& initial_state,
                         const std::optional<VecX>& current_ned_m_s,
                         const std::optional<std::string>& allocation,
                         const std::optional<VecX>& allocation_weights, const std::optional<VecX>& noise_std,
                         const std::optional<std::uint64_t>& noise_seed) {
  std::string source;
  const Vehicle vehicle = VehicleArg(vehicle_arg, &source);
  const Model model = MakeModel(vehicle, source);
  const int n = vehicle.thruster_count();

  // As BuildClosedLoopSetup (apps/rovbench/closed_loop_setup.cc): the file, then the arguments.
  ControlScenario file;
  if (scenario) {
    file = LoadControlScenario(Str(*scenario), n);
  } else {
    file.scenario.reference = ReferenceTrajectory::Setpoint((Vec6() << 2, 2, 0, 0, 0, 0).finished());
  }
  ClosedLoopScenario& sc = file.scenario;
  if (duration_s) sc.duration_s = *duration_s;
  if (control_period_s) sc.control_period_s = *control_period_s;
  if (plant_substeps) sc.plant_substeps = *plant_substeps;
  if (initial_state) sc.initial_state = SizedVector(*initial_state, 12, "run_closed_loop: initial_state");
  if (current_ned_m_s) {
    sc.environment.current_ned_m_s = SizedVector(*current_ned_m_s, 3, "run_closed_loop: current_ned_m_s");
  }
  if (allocation) {
    file.allocation = ParseAllocation(*allocation);
    file.allocation_weights.resize(0);
  }
  if (allocation_weights)
    file.allocation_weights = SizedVector(*allocation_weights, n, "run_closed_loop: allocation_weights");
  if (noise_std) sc.noise_std = SizedVector(*noise_std, 12, "run_closed_loop: noise_std");
  if (noise_seed) sc.noise_seed = *noise_seed;

  PathLimits limits;
  if (path_limits) {
    for (const auto& [key, value] : *path_limits) {
      const std::string k = py::str(key);
      const double x = value.cast<double>();
      if (k == "speed_m_s") {
        limits.speed_m_s = x;
      } else if (k == "acceleration_m_s2") {
        limits.acceleration_m_s2 = x;
      } else if (k == "angular_rate_rad_s") {
        limits.angular_rate_rad_s = x;
      } else if (k == "angular_accel_rad_s2") {
        limits.angular_accel_rad_s2 = x;
      } else {
        Bad(
            fmt::format("run_closed_loop: path_limits: unknown key '{}' (allowed: speed_m_s, "
                        "acceleration_m_s2, angular_rate_rad_s, angular_accel_rad_s2)",
                        k));
      }
    }
  }
  if (waypoints) {
    if (!target.is_none() || decoupled)
      Bad("run_closed_loop: give waypoints, or a target (optionally decoupled)");
    std::vector<Waypoint> wps;
    for (const auto& item : *waypoints) {
      if (!py::isinstance<py::dict>(item))
        Bad("run_closed_loop: waypoints: each is a dict {'pose': ..., 'hold_s': s}");
      const py::dict d = item.cast<py::dict>();
      if (!d.contains("pose")) Bad("run_closed_loop: waypoints: each needs a 'pose'");
      Waypoint w;
      w.pose = PoseArg(d["pose"], "run_closed_loop: waypoints: pose");
      if (d.contains("hold_s")) w.hold_s = d["hold_s"].cast<double>();
      for (const auto& [key, value] : d) {
        const std::string k = py::str(key);
        if (k != "pose" && k != "hold_s") Bad(fmt::format("run_closed_loop: waypoints: unknown key '{}'", k));
      }
      wps.push_back(w);
    }
    sc.reference = ReferenceTrajectory::Waypoints(sc.initial_state.head<6>(), wps, limits);
  } else if (!target.is_none() || decoupled) {
    const Vec6 goal =
        target.is_none() ? sc.reference.final_pose() : PoseArg(target, "run_closed_loop: target");
    sc.reference = decoupled
                       ? ReferenceTrajectory::DecoupledManoeuvre(sc.initial_state.head<6>(), goal, limits)
                       : ReferenceTrajectory::Setpoint(goal);
  }
  ValidateClosedLoopScenario(sc, scenario ? Str(*scenario) : "run_closed_loop");

  // A label of the file's controllers, else a type (as ResolveController).
  ControllerSpec spec;
  bool from_file = false;
  for (const ControllerSpec& c : file.controllers) {
    if (ControllerLabel(c) == controller) {
      if (!preset.empty()) {
        Bad(
            fmt::format("run_closed_loop: preset: '{}' names a controller of the scenario file, which sets "
                        "its own preset",
                        controller));
      }
      spec = c;
      from_file = true;
    }
  }
  if (!from_file) {
    spec.type = controller;
    spec.preset = preset;
  }
  if (!label.empty()) spec.label = label;
  if (gains) {
    for (const auto& [key, value] : *gains) {
      const std::string name = py::str(key);
      // One number (also a numpy scalar) for every degree of freedom, or a sequence of 1 or 6.
      const VecX v =
          py::hasattr(value, "__len__") ? value.cast<VecX>() : VecX(VecX::Constant(1, value.cast<double>()));
      CheckControllerGain(spec.type, name, v);
      bool replaced = false;
      for (auto& [existing, old] : spec.gains) {
        if (existing == name) {
          old = v;
          replaced = true;
        }
      }
      if (!replaced) spec.gains.emplace_back(name, v);
    }
  }
  const auto ctrl = MakeController(spec, model);
  const Allocator allocator(model, file.allocation, file.allocation_weights);
  ClosedLoopResult r;
  {
    py::gil_scoped_release release;
    r = RunClosedLoop(model, *ctrl, allocator, sc);
  }
  py::dict d;
  d["label"] = ControllerLabel(spec);
  d["t"] = ReadOnly(r.t);
  d["states"] = Rows(r.states);
  d["commands"] = Rows(r.commands);
  d["reference"] = Rows(r.reference);
  d["tau_demand"] = Rows(r.tau_demand);
  d["tau_unmet"] = Rows(r.tau_unmet);
  d["saturated_samples"] = r.saturated_samples;
  d["control_period_s"] = sc.control_period_s;
  d["wall_time_s"] = r.wall_time_s;
  d["diagnostics"] = ctrl->Diagnostics();
  d["metrics"] = MetricsDict(ComputeMetrics(r, sc.control_period_s));
  return d;
}

ExperimentSetup SetupFor(const std::string& noise, const std::string& what) {
  ExperimentSetup setup;
  if (noise == "book") {
    setup.sensors = NoisyBookSensors();
  } else if (noise != "none") {
    Bad(fmt::format("{}: noise '{}' (expected 'none' or 'book')", what, noise));
  }
  return setup;
}

void BindRuns(py::module_& m) {
  m.def("simulate", &Simulate, kSimulateDoc, "vehicle"_a = py::none(), "voltages"_a = py::none(),
        "input_times"_a = py::none(), "input_commands"_a = py::none(), "interpolation"_a = "previous",
        "duration_s"_a = py::none(), "sample_time_s"_a = py::none(), "solver"_a = py::none(),
        "rtol"_a = py::none(), "atol"_a = py::none(), "step_s"_a = py::none(), "initial_state"_a = py::none(),
        "current_ned_m_s"_a = py::none(), "scenario"_a = py::none());

  m.def(
      "write_result",
      [](const py::dict& result, const fs::path& path) {
        WriteResult(SimulationFromDict(result), Str(path));
      },
      "result"_a, "path"_a,
      "Writes a run's t, states, commands (a dict as simulate returns) as CSV (.csv: t, x..r, u1..un) or MAT "
      "(.mat: t, eout, bout, u as the book's scripts name them), atomically. RunError for a non-finite "
      "value.");
  m.def(
      "read_result",
      [](const fs::path& path) {
        const std::string p = Str(path);
        return SimulationDict(HasMatExtension(p) ? ReadResultMat(p) : ReadResultCsv(p));
      },
      "path"_a,
      "Reads a result file (.csv or .mat as write_result writes them): {t, states, commands, ...}.");

  m.def(
      "linearize",
      [](const py::object& vehicle_arg, const std::optional<VecX>& x0, const std::optional<VecX>& u0,
         const std::optional<VecX>& current_ned_m_s, const std::optional<std::string>& plane) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        const int n = model.vehicle.thruster_count();
        const Vec12 x = x0 ? Vec12(SizedVector(*x0, 12, "linearize: x0")) : Vec12(Vec12::Zero());
        const VecX u =
            u0 ? SizedVector(*u0, n, "linearize: u0 (one command per thruster)") : VecX(VecX::Zero(n));
        if (!plane) {
          const Vec3 c = current_ned_m_s
                             ? Vec3(SizedVector(*current_ned_m_s, 3, "linearize: current_ned_m_s"))
                             : Vec3(Vec3::Zero());
          return LinearizeFull(model, x, u, c);
        }
        if (current_ned_m_s) Bad("linearize: current_ned_m_s applies to the full model only (plane=None)");
        const ReducedModel rm = MakeReducedModel(model, ParsePlane(*plane));
        return LinearizeReduced(rm, RestrictState(rm, x), u);
      },
      "vehicle"_a = py::none(), "x0"_a = py::none(), "u0"_a = py::none(), "current_ned_m_s"_a = py::none(),
      "plane"_a = py::none(),
      "Exact linearisation A = df/dx, B = df/du (automatic differentiation) about the state x0 (12: [m, rad, "
      "m/s, rad/s], default rest) and commands u0 [V] (default 0), saturation ignored. plane=None: the full "
      "model (states x..r, inputs u1..un, C = I, D = 0), optionally in a current [m/s, NED]; "
      "plane='station-keeping', 'horizontal' or 'vertical': that reduced model (Sects. 1.5-1.6) about the "
      "in-plane part of x0.");
  m.def(
      "state_derivative",
      [](const py::object& vehicle_arg, const VecX& x, const std::optional<VecX>& u,
         const std::optional<VecX>& current_ned_m_s) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        const int n = model.vehicle.thruster_count();
        const Vec12 state = SizedVector(x, 12, "state_derivative: x");
        const VecX commands =
            u ? SizedVector(*u, n, "state_derivative: u (one command per thruster)") : VecX(VecX::Zero(n));
        const Vec3 c = current_ned_m_s
                           ? Vec3(SizedVector(*current_ned_m_s, 3, "state_derivative: current_ned_m_s"))
                           : Vec3(Vec3::Zero());
        VecX saturated;
        const Vec6 tau = ThrusterWrench(model, commands, &saturated);
        return VecX(StateDerivative<double>(model, state, tau, c));
      },
      "vehicle"_a, "x"_a, "u"_a = py::none(), "current_ned_m_s"_a = py::none(),
      "The right-hand side x_dot = f(x, u) of the full model (Eqs. 1.43-1.45) that simulate integrates: x "
      "(12) [m, rad, m/s, rad/s], u thruster commands [V] (saturated, times f_T, through T), current [m/s, "
      "NED]. Returns 12 values [m/s, rad/s, m/s^2, rad/s^2]. No Euler-singularity check.");
  m.def(
      "book_linear_model",
      [](const py::object& vehicle_arg, int states, const std::string& plane, double u_o, double v_o,
         double w_o, double r_o, double psi_o) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        BookPlane p = BookPlane::Vertical;
        if (plane == "horizontal") {
          p = BookPlane::Horizontal;
        } else if (plane != "vertical") {
          Bad(fmt::format("book_linear_model: plane '{}' (expected 'vertical' or 'horizontal')", plane));
        }
        const BookOperatingPoint op{u_o, v_o, w_o, r_o, psi_o};
        if (states == 6) return BookVelocityModel(model, p, op);
        if (states == 12) return BookPlaneModel(model, p, op);
        Bad(fmt::format("book_linear_model: states {} (expected 6 or 12)", states));
      },
      "vehicle"_a = py::none(), "states"_a = 6, "plane"_a = "vertical", "u_o"_a = 0.0, "v_o"_a = 0.0,
      "w_o"_a = 0.0, "r_o"_a = 0.0, "psi_o"_a = 0.0,
      "The book's frozen-coefficient linear model (erratum 5): states=6, the velocity model of Eqs. 4.1-4.2, "
      "A = -M^-1 (C(nu_o) + D_L), B = M^-1 T F_T; states=12, Eqs. 1.101-1.102 with x = [nu; eta]. Coriolis "
      "frozen on the vertical (Eq. 1.98: u_o, w_o) or horizontal (Eq. 1.103: u_o, v_o, r_o) plane; operating "
      "point [m/s, rad/s, rad]. Sect. 4.1 uses u_o = 0.001, w_o = 0.05, psi_o = pi/2.");

  m.def("controller_types", &ControllerTypes,
        "The controller types, in the order `rovbench compare` runs them.");
  m.def("controller_presets", &ControllerPresets, "type"_a, "The gain presets of a type, its default first.");
  m.def("controller_gain_names", &ControllerGainNames, "type"_a,
        "The gains a type takes, with units and sizes, e.g. 'kp [N/m, N m/rad] (6)'.");
  m.def("run_closed_loop", &RunClosedLoopPy, kClosedLoopDoc, "controller"_a = "pid-p", "preset"_a = "",
        "gains"_a = py::none(), "label"_a = "", "vehicle"_a = py::none(), "scenario"_a = py::none(),
        "target"_a = py::none(), "decoupled"_a = false, "waypoints"_a = py::none(),
        "path_limits"_a = py::none(), "duration_s"_a = py::none(), "control_period_s"_a = py::none(),
        "plant_substeps"_a = py::none(), "initial_state"_a = py::none(), "current_ned_m_s"_a = py::none(),
        "allocation"_a = py::none(), "allocation_weights"_a = py::none(), "noise_std"_a = py::none(),
        "noise_seed"_a = py::none());
  m.def(
      "closed_loop_metrics",
      [](const VecX& t, const MatX& states, const MatX& commands, const MatX& reference,
         double control_period_s, long saturated_samples) {
        const Eigen::Index N = t.size();
        if (states.rows() != N || states.cols() != 12) {
          Bad(fmt::format("closed_loop_metrics: states is {}x{}, expected {}x12", states.rows(),
                          states.cols(), N));
        }
        if (commands.rows() != N) {
          Bad(fmt::format("closed_loop_metrics: commands has {} rows, expected {}", commands.rows(), N));
        }
        if (reference.rows() != N || reference.cols() != 6) {
          Bad(fmt::format("closed_loop_metrics: reference is {}x{}, expected {}x6", reference.rows(),
                          reference.cols(), N));
        }
        ClosedLoopResult r;
        r.t = t;
        r.states = states.transpose();
        r.commands = commands.transpose();
        r.reference = reference.transpose();
        r.saturated_samples = saturated_samples;
        return MetricsDict(ComputeMetrics(r, control_period_s));
      },
      kMetricsDoc, "t"_a, "states"_a, "commands"_a, "reference"_a, "control_period_s"_a,
      "saturated_samples"_a = 0);
}

void BindIdentification(py::module_& m) {
  m.def(
      "least_squares", [](const MatX& H, const VecX& y) { return LeastSquaresDict(LeastSquares(H, y)); },
      "H"_a, "y"_a,
      "Batch least squares theta = argmin ||y - H theta|| (Eq. 3.19) by column-scaled pivoted QR: {theta, "
      "covariance sigma^2 (H'H)^-1, std_dev, residuals, rss, sigma2, r_squared, r_squared_origin, rows, "
      "params}. InputError for a rank-deficient H (the rank is given), N <= p, non-finite data.");
  m.def(
      "identify_heave",
      [](const VecX& w, const VecX& w_dot, const VecX& thrust, double mass_kg, bool quadratic,
         const std::optional<double>& rls_lambda) {
        HeaveOptions options;
        options.mass = mass_kg;
        options.quadratic = quadratic;
        HeaveEstimate e;
        if (rls_lambda) {
          RlsOptions rls;
          rls.lambda = *rls_lambda;
          e = IdentifyHeaveRls(w, w_dot, thrust, options, rls);
        } else {
          e = IdentifyHeaveBatch(w, w_dot, thrust, options);
        }
        return py::dict("theta"_a = ReadOnly(e.theta), "covariance"_a = ReadOnly(e.covariance),
                        "alpha"_a = e.alpha, "beta"_a = e.beta, "gamma"_a = e.gamma,
                        "added_mass"_a = e.added_mass, "linear_damping"_a = e.linear_damping,
                        "quadratic_damping"_a = e.quadratic_damping, "added_mass_sd"_a = e.added_mass_sd,
                        "linear_damping_sd"_a = e.linear_damping_sd,
                        "quadratic_damping_sd"_a = e.quadratic_damping_sd);
      },
      "w"_a, "w_dot"_a, "thrust"_a, "mass_kg"_a = 75.0, "quadratic"_a = false, "rls_lambda"_a = py::none(),
      "Heave test (Sect. 3.6.4.1, Eqs. 3.14-3.23): from the heave velocity w [m/s], its rate w_dot [m/s^2] "
      "and the total heave thrust [N] (one entry per sample), the regression w_dot = alpha Z - beta w [- "
      "gamma |w| w]. Batch least squares, or RLS with forgetting factor rls_lambda in (0, 1]. Returns "
      "{added_mass A33 [kg], linear_damping D_L33 [N s/m], quadratic_damping D_Q33 [N s^2/m^2] (NaN unless "
      "quadratic), their _sd (NaN for RLS), alpha [1/kg], beta [1/s], gamma [1/m], theta, covariance}.");
  m.def(
      "fit_drag",
      [](const VecX& speed, const VecX& force, bool linear) {
        return DragDict(linear ? FitDragQuadraticLinear(speed, force) : FitDragQuadratic(speed, force));
      },
      "speed"_a, "force"_a, "linear"_a = true,
      "Drag law through the origin from a CFD table (Sect. 3.6.2, Figs. 3.9-3.10): F = quadratic |v| v + "
      "linear v (linear=False: quadratic only). Speeds [m/s or rad/s], forces [N or N m]. Returns "
      "{quadratic, linear, quadratic_sd, linear_sd, r_squared, r_squared_origin, fit}.");
  m.def(
      "fit_yaw_steady_state",
      [](const VecX& rate, const VecX& moment) { return DragDict(FitYawSteadyState(rate, moment)); },
      "rate"_a, "moment"_a,
      "Eq. 3.26 from steady (r [rad/s], N [N m]) pairs (Figs. 3.22-3.23): N = N_|r|r |r| r + N_r r; the book "
      "gets 5.4815 and 4.6114. Returns fit_drag's dict (quadratic = N_|r|r, linear = N_r).");
  m.def(
      "fit_yaw_model",
      [](const VecX& rate, const VecX& rate_dot, const VecX& moment) {
        const YawFit f = FitYawModel(rate, rate_dot, moment);
        return py::dict("inertia"_a = f.model.inertia, "quadratic"_a = f.model.quadratic,
                        "linear"_a = f.model.linear, "fit"_a = LeastSquaresDict(f.fit));
      },
      "rate"_a, "rate_dot"_a, "moment"_a,
      "All three yaw coefficients of Eq. 3.24 from one record: N = N_rdot r_dot + N_|r|r |r| r + N_r r (r "
      "[rad/s], r_dot [rad/s^2], N [N m]): {inertia [kg m^2], quadratic [N m s^2/rad^2], linear [N m s/rad], "
      "fit}.");
  m.def(
      "fit_free_decay",
      [](const VecX& t, const VecX& x, double inertia, double stiffness, double added_mass,
         double linear_damping, double quadratic_damping, bool fit_linear, bool fit_quadratic) {
        const FreeDecayRig rig{inertia, stiffness};
        FreeDecayGuess guess;
        guess.added_mass = added_mass;
        guess.linear_damping = linear_damping;
        guess.quadratic_damping = quadratic_damping;
        guess.fit_linear = fit_linear;
        guess.fit_quadratic = fit_quadratic;
        FreeDecayEstimate e;
        {
          py::gil_scoped_release release;
          e = FitFreeDecay(t, x, rig, guess);
        }
        return py::dict("added_mass"_a = e.added_mass, "linear_damping"_a = e.linear_damping,
                        "quadratic_damping"_a = e.quadratic_damping, "x0"_a = e.x0, "v0"_a = e.v0,
                        "added_mass_std"_a = e.added_mass_std, "linear_damping_std"_a = e.linear_damping_std,
                        "quadratic_damping_std"_a = e.quadratic_damping_std,
                        "rms_residual"_a = e.rms_residual, "iterations"_a = e.iterations,
                        "status"_a = e.status, "predicted"_a = ReadOnly(e.predicted));
      },
      "t"_a, "x"_a, "inertia"_a, "stiffness"_a = 0.0, "added_mass"_a = 0.0, "linear_damping"_a = 1.0,
      "quadratic_damping"_a = 1.0, "fit_linear"_a = true, "fit_quadratic"_a = true,
      "Free-decay fit (Sects. 3.2-3.3, Eqs. 3.4-3.5): (m + m_a) x'' + D_L x' + D_Q |x'| x' + k x = 0 fitted "
      "to x(t) [m or rad] by Levenberg-Marquardt on the simulated response. inertia m [kg, kg m^2] and "
      "stiffness k [N/m, N m/rad] are known (k = 0 holds the added mass at its guess); the other values are "
      "starting guesses. Returns the estimates with standard deviations, the fitted x0, v0, rms_residual, "
      "iterations, status, predicted x. Releases the GIL.");
  m.def("differentiate", &Differentiate, "x"_a, "dt"_a,
        "dx/dt of a uniformly sampled signal (period dt [s]): central differences inside, second-order "
        "one-sided at the ends.");

  m.def(
      "heave_step_experiment",
      [](const py::object& vehicle_arg, double total_force_N, double stop_depth_m, double duration_s,
         const std::string& noise, std::uint64_t seed) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        HeaveStepOptions o;
        o.total_force_N = total_force_N;
        o.stop_depth_m = stop_depth_m;
        o.duration_s = duration_s;
        const ExperimentSetup setup = SetupFor(noise, "heave_step_experiment");
        std::mt19937_64 rng(seed);
        Experiment e;
        {
          py::gil_scoped_release release;
          e = HeaveStep(model, o, setup, rng);
        }
        return ExperimentDict(e);
      },
      "vehicle"_a = py::none(), "total_force_N"_a = 10.0, "stop_depth_m"_a = 1.0, "duration_s"_a = 60.0,
      "noise"_a = "none", "seed"_a = 1,
      "The book's heave step (Sect. 3.6.4.1) simulated on the vehicle: T3 = T4 giving total_force_N [N] "
      "down, from rest until z >= stop_depth_m [m] or duration_s [s], sensors at 100 Hz (noise 'none' or "
      "'book': NoisyBookSensors, seeded). Returns {name, t (N,), commands (N x n) [V], channels {u, v, w, p, "
      "q, r, phi, theta, psi, ax, ay, az, pdot, qdot, rdot, z: (N,)}, units {channel: unit}, truth: "
      "simulate's dict}.");
  m.def(
      "yaw_constant_experiment",
      [](const py::object& vehicle_arg, const std::vector<double>& commands_V, double duration_s,
         const std::string& noise, std::uint64_t seed) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        YawConstantOptions o;
        o.commands_V = commands_V;
        o.duration_s = duration_s;
        const ExperimentSetup setup = SetupFor(noise, "yaw_constant_experiment");
        std::mt19937_64 rng(seed);
        std::vector<Experiment> runs;
        {
          py::gil_scoped_release release;
          runs = YawConstant(model, o, setup, rng);
        }
        py::list out;
        for (const Experiment& e : runs) out.append(ExperimentDict(e));
        return out;
      },
      "vehicle"_a = py::none(), "commands_V"_a = std::vector<double>{1.3, 1.5, 1.7, 1.9, 2.1, 2.3, 2.5, 2.7},
      "duration_s"_a = 30.0, "noise"_a = "none", "seed"_a = 1,
      "The constant-yaw tests of Sect. 3.6.4.2 (Fig. 3.22): one run per command [V] on the yaw pattern (T1, "
      "T2, T5, T6), each from rest for duration_s [s]. A list of heave_step_experiment-like dicts.");
  m.def(
      "free_decay_experiment",
      [](const py::object& vehicle_arg, int dof, double initial_velocity, double initial_displacement,
         double duration_s, const std::string& noise, std::uint64_t seed) {
        std::string source;
        const Model model = MakeModel(VehicleArg(vehicle_arg, &source), source);
        FreeDecayOptions o;
        o.dof = dof;
        o.initial_velocity = initial_velocity;
        o.initial_displacement = initial_displacement;
        o.duration_s = duration_s;
        const ExperimentSetup setup = SetupFor(noise, "free_decay_experiment");
        std::mt19937_64 rng(seed);
        Experiment e;
        {
          py::gil_scoped_release release;
          e = FreeDecay(model, o, setup, rng);
        }
        return ExperimentDict(e);
      },
      "vehicle"_a = py::none(), "dof"_a = 2, "initial_velocity"_a = 0.3, "initial_displacement"_a = 0.0,
      "duration_s"_a = 30.0, "noise"_a = "none", "seed"_a = 1,
      "Free decay (Sects. 3.2-3.3): commands zero, released with nu(dof) = initial_velocity [m/s, rad/s] and "
      "eta(dof) = initial_displacement [m, rad] (dof 0..5: surge .. yaw). Dict as heave_step_experiment.");
}

void BindMat(py::module_& m) {
  m.def(
      "write_vehicle_mat", [](const Vehicle& v, const fs::path& path) { WriteVehicleMat(v, Str(path)); },
      "vehicle"_a, "path"_a,
      "Writes a vehicle as a MAT file in the book's variable names: m, W, B, g, rg, rb, zb, I, Ix, Iy, Iz, M "
      "(M_RB), Ma (= -M_A: the derivatives X_udot ... with their sign, so ML = M - Ma), DL, DQ, T, fT, umin, "
      "umax, name (docs/file-formats.md).");
  m.def(
      "read_vehicle_mat", [](const fs::path& path) { return ReadVehicleMat(Str(path)); }, "path"_a,
      "Reads a vehicle from a MAT file, tolerating a file with only the book's variables (Ma, DL, DQ, T, W, "
      "B, zb or rb, m or M, I or Ix/Iy/Iz or M; defaults g = 9.81, fT = 1, +-100 V). InputError naming the "
      "file and the variable.");
  m.def(
      "write_state_space_mat",
      [](const StateSpace& s, const fs::path& path) { WriteStateSpaceMat(s, Str(path)); }, "model"_a,
      "path"_a,
      "Writes A, B, C, D, Ts and StateName, InputName, OutputName (cell arrays) for MATLAB's ss().");
  m.def(
      "read_state_space_mat", [](const fs::path& path) { return ReadStateSpaceMat(Str(path)); }, "path"_a,
      "Reads A, B, C, D (required), Ts and the name cell arrays (optional) from a MAT file.");
}

}  // namespace
// ---- Monte Carlo ---------------------------------------------------------------------------------

// rovbench.montecarlo: samples [first, last) of a study as arrays. The study is described by text or
// files the caller names, so that a Dask worker can be handed the same arguments and rebuild it.
py::dict MonteCarloPy(long samples, const std::vector<std::string>& controllers, std::uint64_t seed,
                      int threads, long first, const std::optional<long>& last, const py::object& vehicle_arg,
                      const std::optional<fs::path>& scenario,
                      const std::optional<std::string>& scenario_yaml,
                      const std::optional<fs::path>& uncertainty,
                      const std::optional<std::string>& uncertainty_yaml,
                      const std::optional<double>& duration_s, const std::string& design) {
  MonteCarloOptions o;
  std::string source;
  o.vehicle = VehicleArg(vehicle_arg, &source);
  o.samples = samples;
  o.seed = seed;
  o.threads = threads;
  if (scenario && scenario_yaml) Bad("montecarlo: give scenario or scenario_yaml, not both");
  if (uncertainty && uncertainty_yaml) Bad("montecarlo: give uncertainty or uncertainty_yaml, not both");
  ControlScenario file;
  const bool has_file = scenario || scenario_yaml;
  if (scenario) file = LoadControlScenario(Str(*scenario), o.vehicle.thruster_count());
  if (scenario_yaml)
    file = ControlScenarioFromYaml(*scenario_yaml, o.vehicle.thruster_count(), "scenario_yaml");
  if (has_file) {
    o.scenario = file.scenario;
    o.allocation = file.allocation;
    o.allocation_weights = file.allocation_weights;
  }
  if (duration_s) o.scenario.duration_s = *duration_s;
  if (uncertainty) o.uncertainty = LoadUncertainty(Str(*uncertainty));
  if (uncertainty_yaml) o.uncertainty = UncertaintyFromYaml(*uncertainty_yaml, "uncertainty_yaml");
  if (design == "drawn") {
    o.design = ControllerDesign::Drawn;
  } else if (design != "nominal") {
    Bad(fmt::format("montecarlo: design: '{}' (expected 'nominal' or 'drawn')", design));
  }
  // A label of the scenario's controllers, else a controller type (as the CLI's --controllers).
  o.controllers.clear();
  for (const std::string& name : controllers) {
    ControllerSpec spec;
    spec.type = name;
    for (const ControllerSpec& c : file.controllers) {
      if (ControllerLabel(c) == name) spec = c;
    }
    o.controllers.push_back(spec);
  }
  MonteCarloResult r;
  {
    py::gil_scoped_release release;
    r = RunMonteCarlo(o, first, last.value_or(samples));
  }
  const auto S = static_cast<py::ssize_t>(r.samples.size());
  const auto C = static_cast<py::ssize_t>(r.controllers.size());
  const auto P = static_cast<py::ssize_t>(r.parameters.size());
  const auto M = static_cast<py::ssize_t>(kMonteCarloMetricCount);
  py::array_t<long> index(S);
  py::array_t<std::uint64_t> seeds(S);
  py::array_t<double> drawn({S, P});
  py::array_t<bool> ok({S, C});
  py::array_t<double> values({S, C, M});
  py::list reasons;
  auto ix = index.mutable_unchecked<1>();
  auto sd = seeds.mutable_unchecked<1>();
  auto dr = drawn.mutable_unchecked<2>();
  auto okv = ok.mutable_unchecked<2>();
  auto val = values.mutable_unchecked<3>();
  for (py::ssize_t s = 0; s < S; ++s) {
    const SampleResult& sample = r.samples[static_cast<std::size_t>(s)];
    ix(s) = sample.index;
    sd(s) = sample.seed;
    for (py::ssize_t p = 0; p < P; ++p) dr(s, p) = sample.parameters[static_cast<std::size_t>(p)];
    py::list row;
    for (py::ssize_t c = 0; c < C; ++c) {
      const ControllerOutcome& out = sample.outcomes[static_cast<std::size_t>(c)];
      okv(s, c) = out.ok;
      row.append(out.reason);
      for (py::ssize_t k = 0; k < M; ++k) val(s, c, k) = out.metrics[static_cast<std::size_t>(k)];
    }
    reasons.append(row);
  }
  py::list metric_names, metric_units, parameter_names, parameter_units;
  for (const MetricInfo& m : MonteCarloMetrics()) {
    metric_names.append(m.name);
    metric_units.append(m.unit);
  }
  for (const ResolvedParameter& p : r.parameters) {
    parameter_names.append(p.name);
    parameter_units.append(p.unit);
  }
  py::dict d;
  d["first"] = r.first;
  d["last"] = r.last;
  d["samples"] = samples;
  d["seed"] = seed;
  d["controllers"] = r.controllers;
  d["metrics"] = metric_names;
  d["metric_units"] = metric_units;
  d["parameters"] = parameter_names;
  d["parameter_units"] = parameter_units;
  d["index"] = index;
  d["sample_seed"] = seeds;
  d["drawn"] = drawn;
  d["ok"] = ok;
  d["values"] = values;
  d["reason"] = reasons;
  d["wall_time_s"] = r.wall_time_s;
  return d;
}

constexpr const char* kMonteCarloDoc =
    R"(Samples [first, last) of a Monte Carlo robustness study (docs/montecarlo.md).

Each sample draws a vehicle (and scenario) from the uncertainty description and runs every
controller on it in closed loop. Sample i uses the seed SampleSeed(seed, i) only, so the result is
the same bit for bit for any `threads` and any split into ranges: rovbench.dask runs chunks of one
study on a cluster and joins them.

controllers: controller types or labels of the scenario's controllers (default ['pid-p']).
vehicle: a Vehicle, a file path or None (the benchmark). scenario / scenario_yaml: a closed-loop
scenario file or its text (default the book's x_d = y_d = 2 m task, 300 s at 100 Hz).
uncertainty / uncertainty_yaml: the uncertainty file or its text (default +-30 % uniform on every
added-mass and damping coefficient). duration_s overrides the scenario's. design: 'nominal'
(controllers designed on the nominal vehicle) or 'drawn'.

Returns a dict: index (S), sample_seed (S), drawn (S x P, in `parameters` order, SI units in
`parameter_units`), ok (S x C), values (S x C x M, in `metrics` order, units in `metric_units`; NaN
where missing: a failed run, or a settling time without a step; +inf: never settled), reason (S
lists of C strings, empty when ok), controllers, metrics, parameters, first, last, samples, seed,
wall_time_s. Failed samples are recorded, not raised; bad arguments raise rovbench.InputError. The
GIL is released while the samples run.)";

void BindMonteCarlo(py::module_& m) {
  m.def("montecarlo", &MonteCarloPy, kMonteCarloDoc, "samples"_a = 100,
        "controllers"_a = std::vector<std::string>{"pid-p"}, "seed"_a = 1, "threads"_a = 1, "first"_a = 0,
        "last"_a = py::none(), "vehicle"_a = py::none(), "scenario"_a = py::none(),
        "scenario_yaml"_a = py::none(), "uncertainty"_a = py::none(), "uncertainty_yaml"_a = py::none(),
        "duration_s"_a = py::none(), "design"_a = "nominal");
  m.def("sample_seed", &SampleSeed, "seed"_a, "index"_a,
        "The seed of sample `index` of a study with seed `seed` (SplitMix64 mix; docs/montecarlo.md).");
}

}  // namespace rovbench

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
  BindVehicle(m);
  BindStateSpace(m);
  BindRuns(m);
  BindIdentification(m);
  BindMat(m);
  BindMonteCarlo(m);
}
