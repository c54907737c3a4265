// The benchmark suite from Python (docs/suite.md): rovbench.suite_list and rovbench.suite_run, which
// takes a controller name or a rovbench.Controller class, as the command line's `suite run` does.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "python_controller.h"
#include "rovbench/app/external.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/factory.h"
#include "rovbench/io/scorecard.h"
#include "rovbench/io/suite_yaml.h"
#include "rovbench/report/suite_report.h"
#include "rovbench/suite/suite.h"

namespace rovbench::python {

using namespace pybind11::literals;
namespace fs = std::filesystem;

namespace {

Suite LoadSuiteArg(const std::optional<fs::path>& suite) {
  const std::string path = suite ? Str(*suite) : DefaultSuitePath();
  if (!fs::exists(path)) throw InputError(fmt::format("suite: {}: no such file", path));
  return LoadSuite(path);
}

py::list SuiteListPy(const std::optional<fs::path>& suite) {
  const Suite s = LoadSuiteArg(suite);
  py::list out;
  for (const SuiteScenario& sc : s.scenarios) {
    out.append(py::dict("name"_a = sc.name, "description"_a = sc.description, "weight"_a = sc.weight,
                        "samples"_a = sc.family ? sc.family->samples : 1));
  }
  return out;
}

py::dict SuiteRunPy(const py::object& controller, const std::string& preset,
                    const std::optional<fs::path>& suite, const std::vector<std::string>& scenarios,
                    int threads, const std::optional<fs::path>& out, bool baseline) {
  Suite s = SelectScenarios(LoadSuiteArg(suite), scenarios);
  ControllerSpec spec;
  if (py::isinstance<py::str>(controller)) {
    spec.type = controller.cast<std::string>();
    spec.preset = preset;
    ControllerLabel(spec);
  } else {
    if (!preset.empty()) throw InputError("suite_run: preset: only with a controller given by name");
    // A class (or factory): every run of the suite needs a fresh instance.
    spec = PythonControllerSpec(controller, "", false, "suite_run: controller");
  }
  SuiteRunOptions o;
  o.threads = threads;
  o.baseline = baseline;
  o.keep_logs = out.has_value();
  SuiteResult r;
  {
    // Python controllers take the GIL for each call (python_controller.h), so worker threads
    // interleave on it: correct, but no faster than one thread.
    py::gil_scoped_release release;
    r = RunSuite(s, spec, IdentifyController(spec), o);
    if (out) WriteSuiteDirectory(Str(*out), s, r);
  }
  py::module_ json = py::module_::import("json");
  return py::dict("scorecard"_a = json.attr("loads")(ScorecardJson(r.scorecard)),
                  "timing"_a = json.attr("loads")(TimingJson(r.timing)));
}

constexpr const char* kSuiteRunDoc = R"(Scores one controller on the benchmark suite (docs/suite.md).

controller: a controller type name ("pid-p", "mpc", ...) or a rovbench.Controller subclass (or a
    factory taking no arguments): each run gets a fresh instance.
preset: the gain preset of a named type ("" = its default).
suite: the suite file (default: rovbench-v1.yaml as shipped).
scenarios: names of the scenarios to run (default: all).
threads: worker threads; the scorecard does not depend on it (Python controllers share the GIL).
out: a directory for scorecard.json, scorecard.md, timing.json, report.html and runs/ (none: nothing
    is written).
baseline: also run the tuned PID-P on each scenario for the report's overlays.

Returns {"scorecard": the scorecard.json contents as a dict, "timing": timing.json as a dict}. A
controller that fails a run (an exception, a non-finite output) is recorded in the scorecard, not
raised. ValueError for a bad suite, name or preset.)";

}  // namespace

void BindSuite(py::module_& m) {
  m.def("suite_list", &SuiteListPy, "suite"_a = py::none(),
        "The scenarios of a suite (default: rovbench-v1.yaml): name, description, weight, samples.");
  m.def("suite_run", &SuiteRunPy, kSuiteRunDoc, "controller"_a = "pid-p", "preset"_a = "",
        "suite"_a = py::none(), "scenarios"_a = std::vector<std::string>{}, "threads"_a = 1,
        "out"_a = py::none(), "baseline"_a = true);
}

}  // namespace rovbench::python
