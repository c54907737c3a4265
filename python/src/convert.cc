#include "convert.h"

#include <fmt/format.h>

#include "rovbench/common/errors.h"

namespace rovbench::python {

namespace fs = std::filesystem;

py::array ReadOnly(const VecX& v) { return ReadOnly<VecX>(v); }

py::array ComplexArray(const std::vector<std::complex<double>>& z) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(z.size()));
  auto w = a.mutable_unchecked<1>();
  for (size_t i = 0; i < z.size(); ++i) w(static_cast<py::ssize_t>(i)) = z[i];
  return a;
}

py::array Rows(const MatX& columns) { return ReadOnly(MatX(columns.transpose())); }

std::string Str(const fs::path& p) { return p.string(); }

void Bad(const std::string& what) { throw InputError(what); }

VecX SizedVector(const VecX& v, Eigen::Index n, const std::string& what) {
  if (v.size() != n) Bad(fmt::format("{}: expected {} values, got {}", what, n, v.size()));
  return v;
}

Mat6 Mat6OrDiagonal(const MatX& m, const std::string& what) {
  if (m.rows() == 6 && m.cols() == 6) return m;
  if ((m.rows() == 1 || m.cols() == 1) && m.size() == 6)
    return Vec6(Eigen::Map<const Vec6>(m.data())).asDiagonal();
  Bad(fmt::format("{}: expected a 6x6 matrix or 6 diagonal entries, got {}x{}", what, m.rows(), m.cols()));
}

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

VehicleRequest VehicleArg(const py::object& o) {
  VehicleRequest r;
  if (o.is_none()) return r;  // the built-in benchmark ROV
  if (py::isinstance<Vehicle>(o)) {
    r.vehicle = o.cast<Vehicle>();
    r.source = fmt::format("vehicle '{}'", r.vehicle->name);
    return r;
  }
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) {
    r.file = Str(o.cast<fs::path>());
    return r;
  }
  throw py::type_error("vehicle: expected a rovbench.Vehicle, a vehicle file path (.yaml or .mat) or None");
}

void ShowWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) {
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
  }
}

Model ModelArg(const py::object& o) {
  VehicleSetup v = BuildVehicle(VehicleArg(o));
  ShowWarnings(v.warnings);
  return std::move(v.model);
}

ArgNames PyNames(const std::string& function) {
  // The request's fields as the Python arguments spell them, where the two differ.
  return ArgNames{[function](const std::string& field) {
                    std::string arg = field;
                    if (field == "scenario_file") arg = "scenario";
                    if (field == "inputs") arg = "input_times/input_commands";
                    if (field == "rk4_step_s") arg = "step_s";
                    return function + ": " + arg;
                  },
                  function};
}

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

}  // namespace rovbench::python
