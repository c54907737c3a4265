// The learning environment's engine (docs/learning.md): rovbench._BatchSimulator over
// learn/batch_simulator.h, which rovbench.VecEnv and rovbench.Env (python/rovbench/envs.py) wrap in
// Gymnasium's conventions. Here: argument conversion, fresh numpy arrays that Step writes into
// directly (no copy of the observations), and the GIL released while the envs step.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "rovbench/app/requests.h"
#include "rovbench/common/errors.h"
#include "rovbench/io/uncertainty_yaml.h"
#include "rovbench/learn/batch_simulator.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

namespace {

double Number(const py::handle& o, const std::string& what) {
  try {
    return o.cast<double>();
  } catch (const py::cast_error&) {
    Bad(fmt::format("{}: expected a number, got {}", what,
                    std::string(py::str(py::type::of(o).attr("__name__")))));
  }
}

VecX Vector(const py::handle& o, Eigen::Index n, const std::string& what) {
  if (py::isinstance<py::float_>(o) || py::isinstance<py::int_>(o))
    return VecX::Constant(n, o.cast<double>());
  VecX v;
  try {
    v = o.cast<VecX>();
  } catch (const py::cast_error&) {
    Bad(fmt::format("{}: expected {} numbers", what, n));
  }
  return SizedVector(v, n, what);
}

// Keys of a dict argument, each checked against the fields it may set.
template <typename F>
void Fields(const py::object& o, const std::string& what, const std::vector<std::string>& keys, F&& set) {
  if (o.is_none()) return;
  if (!py::isinstance<py::dict>(o))
    Bad(fmt::format("{}: expected a dict with keys {}", what, fmt::join(keys, ", ")));
  for (const auto& [k, v] : o.cast<py::dict>()) {
    const std::string key = py::str(k);
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      Bad(fmt::format("{}: unknown key '{}' (expected {})", what, key, fmt::join(keys, ", ")));
    set(key, v, what + "." + key);
  }
}

std::uint64_t SeedArg(const py::handle& o, const std::string& what) {
  // Python and numpy integers (anything with __index__), not bools or floats.
  if (py::isinstance<py::bool_>(o) || !py::hasattr(o, "__index__"))
    Bad(fmt::format("{}: expected a non-negative integer, got {}", what, std::string(py::repr(o))));
  try {
    return o.attr("__index__")().cast<std::uint64_t>();
  } catch (const py::cast_error&) {
    Bad(fmt::format("{}: expected an integer in [0, 2**64), got {}", what, std::string(py::repr(o))));
  }
}

// The simulator with the buffers Step writes besides the caller's arrays, and a lock: pybind11 lets
// two Python threads call one object at once once the GIL is released.
class PyBatchSimulator {
 public:
  explicit PyBatchSimulator(BatchSimulatorOptions o) : sim_(std::move(o)) {
    const auto n = static_cast<std::size_t>(sim_.num_envs());
    final_obs_.assign(n * static_cast<std::size_t>(sim_.observation_dim()), 0.0);
    return_.assign(n, 0.0);
    length_.assign(n, 0);
    why_.assign(n, 0);
  }

  BatchSimulator& sim() { return sim_; }
  const BatchSimulator& sim() const { return sim_; }

  py::array_t<double> Reset(const py::object& seed) {
    std::optional<std::uint64_t> s;
    if (!seed.is_none()) s = SeedArg(seed, "reset: seed");
    py::array_t<double> obs({sim_.num_envs(), sim_.observation_dim()});
    double* out = obs.mutable_data();
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      sim_.Reset(s, out);
    }
    return obs;
  }

  // (obs, reward, terminated, truncated, final): final is None, or a dict of the envs whose episode
  // ended in this step: index, observation (k x d), episode_return, episode_length, termination
  // (names) and failure (the plant's message, "" unless the plant stopped it).
  py::tuple Step(const py::array_t<double, py::array::c_style | py::array::forcecast>& actions) {
    const int N = sim_.num_envs(), A = sim_.action_dim(), D = sim_.observation_dim();
    if (actions.ndim() != 2 || actions.shape(0) != N || actions.shape(1) != A) {
      std::vector<py::ssize_t> shape(actions.shape(), actions.shape() + actions.ndim());
      Bad(fmt::format("step: actions: expected shape ({}, {}) (num_envs, action_dim), got ({})", N, A,
                      fmt::join(shape, ", ")));
    }
    py::array_t<double> obs({N, D});
    py::array_t<double> reward(N);
    py::array_t<bool> terminated(N), truncated(N);
    StepOutput out{obs.mutable_data(),
                   reward.mutable_data(),
                   terminated.mutable_data(),
                   truncated.mutable_data(),
                   final_obs_.data(),
                   return_.data(),
                   length_.data(),
                   why_.data()};
    const double* a = actions.data();
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      sim_.Step(a, out);
    }
    const bool* te = terminated.data();
    const bool* tr = truncated.data();
    std::vector<int> ended;
    for (int e = 0; e < N; ++e)
      if (te[e] || tr[e]) ended.push_back(e);
    py::object final = py::none();
    if (!ended.empty()) {
      const auto K = static_cast<py::ssize_t>(ended.size());
      py::array_t<long> index(K);
      py::array_t<double> fobs({K, static_cast<py::ssize_t>(D)});
      py::array_t<double> ret(K);
      py::array_t<long> len(K);
      py::list why, failure;
      for (py::ssize_t k = 0; k < K; ++k) {
        const auto e = static_cast<std::size_t>(ended[static_cast<std::size_t>(k)]);
        index.mutable_at(k) = static_cast<long>(e);
        std::copy_n(final_obs_.data() + e * static_cast<std::size_t>(D), D, fobs.mutable_data(k, 0));
        ret.mutable_at(k) = return_[e];
        len.mutable_at(k) = length_[e];
        const auto t = static_cast<Termination>(why_[e]);
        why.append(TerminationName(t));
        failure.append(t == Termination::PlantFailure ? sim_.last_failure(static_cast<int>(e))
                                                      : std::string());
      }
      py::dict d;
      d["index"] = index;
      d["observation"] = fobs;
      d["episode_return"] = ret;
      d["episode_length"] = len;
      d["termination"] = why;
      d["failure"] = failure;
      final = d;
    }
    return py::make_tuple(obs, reward, terminated, truncated, final);
  }

  py::array_t<double> States() const {
    py::array_t<double> s({sim_.num_envs(), 12});
    for (int e = 0; e < sim_.num_envs(); ++e) {
      const Vec12 x = sim_.state(e);
      std::copy_n(x.data(), 12, s.mutable_data(e, 0));
    }
    return s;
  }
  py::array_t<double> Targets() const {
    py::array_t<double> s({sim_.num_envs(), 6});
    for (int e = 0; e < sim_.num_envs(); ++e) {
      const Vec6 x = sim_.target(e);
      std::copy_n(x.data(), 6, s.mutable_data(e, 0));
    }
    return s;
  }
  template <typename F>
  py::array_t<long> PerEnv(F&& f) const {
    py::array_t<long> s(sim_.num_envs());
    for (int e = 0; e < sim_.num_envs(); ++e) s.mutable_at(e) = static_cast<long>(f(e));
    return s;
  }
  py::array_t<double> Drawn() const {
    const auto P = static_cast<py::ssize_t>(sim_.uncertain_parameters().size());
    py::array_t<double> s({static_cast<py::ssize_t>(sim_.num_envs()), P});
    for (int e = 0; e < sim_.num_envs(); ++e) {
      const std::vector<double>& v = sim_.drawn_values(e);
      for (py::ssize_t p = 0; p < P; ++p)
        s.mutable_at(e, p) =
            static_cast<std::size_t>(p) < v.size() ? v[static_cast<std::size_t>(p)] : std::nan("");
    }
    return s;
  }

 private:
  BatchSimulator sim_;
  std::vector<double> final_obs_, return_;
  std::vector<int> length_;
  std::vector<std::uint8_t> why_;
  std::mutex mutex_;
};

std::unique_ptr<PyBatchSimulator> Make(
    int num_envs, const std::string& task, const py::object& vehicle, const py::object& uncertainty,
    const std::optional<std::string>& uncertainty_yaml, const py::object& seed,
    const std::string& observation, const std::string& action, double control_period_s, int max_episode_steps,
    double tilt_limit_rad, double distance_limit_m, const py::object& current_ned_m_s,
    const py::object& disturbance_N, const py::object& noise_std, const py::object& reward,
    const py::object& setpoint, const py::object& station_keeping, const py::object& waypoints,
    double acceptance_radius_m, bool autoreset) {
  BatchSimulatorOptions o;
  o.num_envs = num_envs;
  o.task = ParseLearningTask(task, "task");
  {
    VehicleSetup v = BuildVehicle(VehicleArg(vehicle));
    ShowWarnings(v.warnings);
    o.vehicle = v.model.vehicle;
  }
  if (!uncertainty.is_none() && uncertainty_yaml) Bad("give uncertainty or uncertainty_yaml, not both");
  if (!uncertainty.is_none()) {
    if (py::isinstance<py::str>(uncertainty) && uncertainty.cast<std::string>() == "default") {
      o.uncertainty = DefaultUncertainty();
    } else if (py::isinstance<py::str>(uncertainty) || py::hasattr(uncertainty, "__fspath__")) {
      o.uncertainty = LoadUncertainty(Str(uncertainty.cast<fs::path>()));
    } else {
      Bad("uncertainty: expected None, 'default' or an uncertainty file path (YAML)");
    }
  }
  if (uncertainty_yaml) o.uncertainty = UncertaintyFromYaml(*uncertainty_yaml, "uncertainty_yaml");
  o.seed = SeedArg(seed, "seed");
  o.observation = ParseObservationKind(observation, "observation");
  o.action = ParseActionKind(action, "action");
  o.control_period_s = control_period_s;
  o.max_episode_steps = max_episode_steps;
  o.tilt_limit_rad = tilt_limit_rad;
  o.distance_limit_m = distance_limit_m;
  if (!current_ned_m_s.is_none())
    o.environment.current_ned_m_s = Vector(current_ned_m_s, 3, "current_ned_m_s");
  if (!disturbance_N.is_none()) {
    o.environment.disturbance.kind = Disturbance::Kind::Constant;
    o.environment.disturbance.frame = Disturbance::Frame::Body;
    o.environment.disturbance.constant = Vector(disturbance_N, 6, "disturbance_N");
  }
  if (!noise_std.is_none()) o.noise_std = Vector(noise_std, 12, "noise_std");
  Fields(reward, "reward", {"position", "attitude", "velocity", "action", "termination_penalty"},
         [&](const std::string& k, const py::handle& v, const std::string& what) {
           if (k == "position") o.reward.position = Number(v, what);
           if (k == "attitude") o.reward.attitude = Vector(v, 3, what);
           if (k == "velocity") o.reward.velocity = Vector(v, 6, what);
           if (k == "action") o.reward.action = Number(v, what);
           if (k == "termination_penalty") o.reward.termination_penalty = Number(v, what);
         });
  if (!setpoint.is_none()) o.setpoint = PoseArg(setpoint, "setpoint");
  Fields(station_keeping, "station_keeping", {"pose", "initial_offset"},
         [&](const std::string& k, const py::handle& v, const std::string& what) {
           if (k == "pose") o.station_keeping.pose = PoseArg(v, what);
           if (k == "initial_offset") o.station_keeping.initial_offset = PoseArg(v, what);
         });
  if (!waypoints.is_none()) {
    o.waypoints.poses.clear();
    if (py::isinstance<py::str>(waypoints) || !py::hasattr(waypoints, "__iter__"))
      Bad("waypoints: expected a sequence of poses (6 numbers or {x: .., y: ..} dicts)");
    int k = 0;
    for (const py::handle& w : waypoints)
      o.waypoints.poses.push_back(PoseArg(w, fmt::format("waypoints[{}]", k++)));
  }
  o.waypoints.acceptance_radius_m = acceptance_radius_m;
  o.autoreset = autoreset;
  return std::make_unique<PyBatchSimulator>(std::move(o));
}

constexpr const char* kClassDoc = R"(The engine of rovbench.VecEnv and rovbench.Env (docs/learning.md).

num_envs benchmark-ROV episodes stepped in lock step on SIMD lanes (one RK4 step of control_period_s
per step). Use rovbench.VecEnv (Gymnasium's vector-env conventions) rather than this class.
reset(seed=None) -> obs (num_envs x obs_dim); step(actions) with actions a float64 array
(num_envs x action_dim, each entry clipped to [-1, 1]) -> (obs, reward, terminated, truncated,
final), final None or a dict of the envs that ended (index, observation, episode_return,
episode_length, termination, failure). The GIL is released while the envs step.)";

}  // namespace

void BindLearn(py::module_& m) {
  py::class_<PyBatchSimulator>(m, "_BatchSimulator", kClassDoc)
      .def(py::init(&Make), "num_envs"_a = 1, "task"_a = "setpoint", "vehicle"_a = py::none(),
           "uncertainty"_a = py::none(), "uncertainty_yaml"_a = py::none(), "seed"_a = 0,
           "observation"_a = "state", "action"_a = "wrench", "control_period_s"_a = 0.01,
           "max_episode_steps"_a = 6000, "tilt_limit_rad"_a = 0.8, "distance_limit_m"_a = 10.0,
           "current_ned_m_s"_a = py::none(), "disturbance_N"_a = py::none(), "noise_std"_a = py::none(),
           "reward"_a = py::none(), "setpoint"_a = py::none(), "station_keeping"_a = py::none(),
           "waypoints"_a = py::none(), "acceptance_radius_m"_a = 0.3, "autoreset"_a = true)
      .def("reset", &PyBatchSimulator::Reset, "seed"_a = py::none(),
           "Starts an episode in every env; with a seed, every env's episode 0 of that seed. -> obs")
      .def("step", &PyBatchSimulator::Step, "actions"_a,
           "One control period for every env -> (obs, reward, terminated, truncated, final).")
      .def_property_readonly("num_envs", [](const PyBatchSimulator& s) { return s.sim().num_envs(); })
      .def_property_readonly("observation_dim",
                             [](const PyBatchSimulator& s) { return s.sim().observation_dim(); })
      .def_property_readonly("action_dim", [](const PyBatchSimulator& s) { return s.sim().action_dim(); })
      .def_property_readonly("observation_low",
                             [](const PyBatchSimulator& s) { return ReadOnly(s.sim().observation_low()); })
      .def_property_readonly("observation_high",
                             [](const PyBatchSimulator& s) { return ReadOnly(s.sim().observation_high()); })
      .def_property_readonly("action_low",
                             [](const PyBatchSimulator& s) { return ReadOnly(s.sim().action_low()); })
      .def_property_readonly("action_high",
                             [](const PyBatchSimulator& s) { return ReadOnly(s.sim().action_high()); })
      .def_property_readonly(
          "wrench_scale", [](const PyBatchSimulator& s) { return ReadOnly(s.sim().wrench_scale()); },
          "The wrench an action entry of 1 asks for, per DOF [N, N m] (6; action='wrench').")
      .def_property_readonly("dt", [](const PyBatchSimulator& s) { return s.sim().dt(); })
      .def_property_readonly("max_episode_steps",
                             [](const PyBatchSimulator& s) { return s.sim().options().max_episode_steps; })
      .def_property_readonly(
          "task", [](const PyBatchSimulator& s) { return LearningTaskName(s.sim().options().task); })
      .def_property_readonly(
          "observation",
          [](const PyBatchSimulator& s) { return ObservationKindName(s.sim().options().observation); })
      .def_property_readonly(
          "action", [](const PyBatchSimulator& s) { return ActionKindName(s.sim().options().action); })
      .def_property_readonly("seed", [](const PyBatchSimulator& s) { return s.sim().options().seed; })
      .def_property_readonly(
          "thruster_count",
          [](const PyBatchSimulator& s) { return s.sim().options().vehicle.thruster_count(); })
      .def_property_readonly("uncertain_parameters",
                             [](const PyBatchSimulator& s) {
                               std::vector<std::string> names;
                               for (const ResolvedParameter& p : s.sim().uncertain_parameters())
                                 names.push_back(p.name);
                               return names;
                             })
      .def("states", &PyBatchSimulator::States, "The true states (num_envs x 12) [m, rad, m/s, rad/s].")
      .def("targets", &PyBatchSimulator::Targets, "Each env's current target pose (num_envs x 6) [m, rad].")
      .def(
          "waypoint_index",
          [](const PyBatchSimulator& s) {
            return s.PerEnv([&](int e) { return s.sim().waypoint_index(e); });
          },
          "Each env's current waypoint (num_envs).")
      .def(
          "episode_index",
          [](const PyBatchSimulator& s) { return s.PerEnv([&](int e) { return s.sim().episode_index(e); }); },
          "Each env's episode count (num_envs).")
      .def(
          "episode_step",
          [](const PyBatchSimulator& s) { return s.PerEnv([&](int e) { return s.sim().episode_step(e); }); },
          "Steps into each env's episode (num_envs).")
      .def("drawn_values", &PyBatchSimulator::Drawn,
           "The drawn uncertain parameters of each env's episode (num_envs x P, uncertain_parameters order).")
      .def_static("instruction_set", &BatchPlant::InstructionSet,
                  "The SIMD instruction set the lanes run on: 'avx512f', 'avx2' or 'sse2'.")
      .def_static("episode_seed", &BatchSimulator::EpisodeSeed, "seed"_a, "env"_a, "episode"_a,
                  "The seed of env's episode: sample_seed(sample_seed(seed, env), episode).");
}

}  // namespace rovbench::python
