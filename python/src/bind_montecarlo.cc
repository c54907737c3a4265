// Monte Carlo robustness studies (docs/montecarlo.md): samples [first, last) of a study as arrays,
// from arguments a Dask worker can be handed again (rovbench.dask).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "python_controller.h"
#include "rovbench/app/requests.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/scenario_yaml.h"
#include "rovbench/io/uncertainty_yaml.h"
#include "rovbench/study/montecarlo.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

namespace {

// rovbench.montecarlo: samples [first, last) of a study as arrays. The study is described by text or
// files the caller names, so that a Dask worker can be handed the same arguments and rebuild it.
py::dict MonteCarloPy(long samples, const std::vector<py::object>& controllers, std::uint64_t seed,
                      int threads, long first, const std::optional<long>& last, const py::object& vehicle_arg,
                      const std::optional<fs::path>& scenario,
                      const std::optional<std::string>& scenario_yaml,
                      const std::optional<fs::path>& uncertainty,
                      const std::optional<std::string>& uncertainty_yaml,
                      const std::optional<double>& duration_s, const std::string& design,
                      const py::object& batch) {
  MonteCarloOptions o;
  if (py::isinstance<py::str>(batch)) {
    const auto b = batch.cast<std::string>();
    if (b != "auto" && b != "off") Bad("montecarlo: batch: '" + b + "' is not 'auto', 'off' or a lane count");
    o.batch = b == "auto" ? kBatchAuto : kBatchOff;
  } else if (py::isinstance<py::int_>(batch) && !py::isinstance<py::bool_>(batch) &&
             batch.cast<long>() >= 1) {
    o.batch = batch.cast<long>();
  } else {
    Bad("montecarlo: batch: expected 'auto', 'off' or a lane count >= 1, got " +
        py::repr(batch).cast<std::string>());
  }
  o.vehicle = ModelArg(vehicle_arg).vehicle;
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
  o.design = ParseControllerDesign(design, "montecarlo: design");
  // A label of the scenario's controllers, else a controller type (as the CLI's --controllers), or
  // a Python controller's class: each sample's run makes its own instance.
  const ArgNames names{[](const std::string&) { return std::string("montecarlo: controllers"); },
                       "montecarlo"};
  o.controllers.clear();
  for (const py::object& c : controllers) {
    o.controllers.push_back(py::isinstance<py::str>(c)
                                ? ResolveController(file, c.cast<std::string>(), "", names)
                                : PythonControllerSpec(c, "", false, names("controllers")));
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

controllers: controller types or labels of the scenario's controllers (default ['pid-p']), or
controllers written in Python given by their class (a rovbench.Controller subclass) or a factory
taking no arguments: every run makes a fresh instance, so an instance is an InputError. Python
controllers take the GIL at every update, so with threads > 1 their runs take turns.
vehicle: a Vehicle, a file path or None (the benchmark). scenario / scenario_yaml: a closed-loop
scenario file or its text (default the book's x_d = y_d = 2 m task, 300 s at 100 Hz).
uncertainty / uncertainty_yaml: the uncertainty file or its text (default +-30 % uniform on every
added-mass and damping coefficient). duration_s overrides the scenario's. design: 'nominal'
(controllers designed on the nominal vehicle) or 'drawn'. batch: 'auto' (default: samples run in
batches on the SIMD lanes, docs/batch.md), 'off' (one at a time on the scalar loop) or a batch size;
the results do not depend on the size, and batched and scalar agree to ~1e-12 (PID-P).

Returns a dict: index (S), sample_seed (S), drawn (S x P, in `parameters` order, SI units in
`parameter_units`), ok (S x C), values (S x C x M, in `metrics` order, units in `metric_units`; NaN
where missing: a failed run, or a settling time without a step; +inf: never settled), reason (S
lists of C strings, empty when ok), controllers, metrics, parameters, first, last, samples, seed,
wall_time_s. Failed samples are recorded, not raised; bad arguments raise rovbench.InputError. The
GIL is released while the samples run.)";

}  // namespace

void BindMonteCarlo(py::module_& m) {
  m.def("montecarlo", &MonteCarloPy, kMonteCarloDoc, "samples"_a = 100,
        "controllers"_a = std::vector<std::string>{"pid-p"}, "seed"_a = 1, "threads"_a = 1, "first"_a = 0,
        "last"_a = py::none(), "vehicle"_a = py::none(), "scenario"_a = py::none(),
        "scenario_yaml"_a = py::none(), "uncertainty"_a = py::none(), "uncertainty_yaml"_a = py::none(),
        "duration_s"_a = py::none(), "design"_a = "nominal", "batch"_a = "auto");
  m.def("sample_seed", &SampleSeed, "seed"_a, "index"_a,
        "The seed of sample `index` of a study with seed `seed` (SplitMix64 mix; docs/montecarlo.md).");
}

}  // namespace rovbench::python
