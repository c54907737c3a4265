#include "rovbench/control/fuzzy.h"

#include <fl/Headers.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <utility>

#include "kinematics.h"
#include "rovbench/common/errors.h"
#include "rovbench/control/allocation.h"

#ifndef ROVBENCH_FUZZY_DIR
// The build defines it as "${PROJECT_SOURCE_DIR}/data/fuzzy"; this fallback serves builds without CMake
// run from the source tree.
#define ROVBENCH_FUZZY_DIR "data/fuzzy"
#endif

namespace rovbench {

namespace {

// fuzzylite appends "{at file::function() [line:N]}" locations, one line each, to its messages: keep
// the first line, which is the reason.
std::string FlReason(const std::exception& e) {
  std::string what = e.what();
  const auto nl = what.find('\n');
  if (nl != std::string::npos) what.resize(nl);
  while (!what.empty() && (what.back() == ' ' || what.back() == '\r')) what.pop_back();
  return what;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("fuzzy rule base {}: cannot open the file", path));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("fuzzy rule base {}: read error", path));
  return s.str();
}

void CheckRange(const std::string& path, const fl::Variable& v) {
  if (v.getMinimum() != -1.0 || v.getMaximum() != 1.0) {
    throw InputError(
        fmt::format("fuzzy rule base {}: variable '{}' has range [{}, {}], must be [-1, 1] "
                    "(the controller scales the normalised values)",
                    path, v.getName(), v.getMinimum(), v.getMaximum()));
  }
}

// Parses and checks a rule base; the engine is the caller's.
std::unique_ptr<fl::Engine> LoadEngine(const std::string& path) {
  const std::string text = ReadFile(path);
  // fuzzylite writes the rules it cannot parse to stderr and drops them; the check below reports them
  // as an InputError instead. The flag is a plain global: set it once, never concurrently.
  static std::once_flag quiet;
  std::call_once(quiet, [] { fl::fuzzylite::setLogging(false); });
  std::unique_ptr<fl::Engine> engine;
  try {
    engine.reset(fl::FllImporter().fromString(text));
  } catch (const std::exception& e) {  // fl::Exception, and std::exceptions from its number parsing
    throw InputError(fmt::format("fuzzy rule base {}: {}", path, FlReason(e)));
  }
  if (!engine) throw InputError(fmt::format("fuzzy rule base {}: fuzzylite returned no engine", path));
  std::string status;
  if (!engine->isReady(&status)) {
    std::replace(status.begin(), status.end(), '\n', ' ');
    while (!status.empty() && status.back() == ' ') status.pop_back();
    throw InputError(fmt::format("fuzzy rule base {}: engine not ready: {}", path, status));
  }
  for (const char* input : {"error", "rate"}) {
    if (!engine->hasInputVariable(input)) {
      throw InputError(fmt::format("fuzzy rule base {}: no input variable '{}'", path, input));
    }
  }
  if (!engine->hasOutputVariable("command")) {
    throw InputError(fmt::format("fuzzy rule base {}: no output variable 'command'", path));
  }
  // Any other variable would be left unset by the controller (a NaN input) or never read.
  for (const fl::InputVariable* v : engine->inputVariables()) {
    if (v->getName() != "error" && v->getName() != "rate") {
      throw InputError(fmt::format("fuzzy rule base {}: unexpected input variable '{}' (only error and rate)",
                                   path, v->getName()));
    }
    CheckRange(path, *v);
  }
  for (const fl::OutputVariable* v : engine->outputVariables()) {
    if (v->getName() != "command") {
      throw InputError(fmt::format("fuzzy rule base {}: unexpected output variable '{}' (only command)", path,
                                   v->getName()));
    }
    CheckRange(path, *v);
  }
  for (const char* name : {"error", "rate"}) {
    if (!engine->getInputVariable(name)->isEnabled()) {
      throw InputError(fmt::format("fuzzy rule base {}: input variable '{}' is disabled", path, name));
    }
  }
  if (!engine->getOutputVariable("command")->isEnabled()) {
    throw InputError(fmt::format("fuzzy rule base {}: output variable 'command' is disabled", path));
  }
  // The importer keeps a rule it could not parse, unloaded, and isReady does not look: a misspelt
  // term would silently remove a rule from the table.
  std::size_t rules = 0;
  for (fl::RuleBlock* block : engine->ruleBlocks()) {
    if (!block->isEnabled()) continue;
    for (std::size_t k = 0; k < block->numberOfRules(); ++k) {
      fl::Rule* rule = block->getRule(k);
      if (!rule->isLoaded()) {
        std::string reason = "cannot be loaded";
        try {
          rule->load(engine.get());
        } catch (const std::exception& e) {
          reason = FlReason(e);
        }
        throw InputError(fmt::format("fuzzy rule base {}: rule '{}': {}", path, rule->getText(), reason));
      }
      if (rule->isEnabled()) ++rules;
    }
  }
  if (rules == 0) throw InputError(fmt::format("fuzzy rule base {}: no enabled rule", path));
  return engine;
}

void CheckScale(const Vec6& v, const char* name, int i, bool zero_ok) {
  if (!std::isfinite(v(i)) || v(i) < 0.0 || (!zero_ok && v(i) == 0.0)) {
    throw InputError(fmt::format("fuzzy controller: {}[{}] ({}) = {} must be finite and {}", name, i,
                                 kDofNames[i], v(i), zero_ok ? "non-negative" : "positive"));
  }
}

}  // namespace

std::string DefaultFuzzyDir() {
  const char* env = std::getenv("ROVBENCH_FUZZY_DIR");
  if (env != nullptr && *env != '\0') return env;
  // An installed program (PREFIX/bin) reads PREFIX/share/rovbench/fuzzy; the build tree's, the
  // source tree's data/fuzzy. (The installed Python package sets ROVBENCH_FUZZY_DIR to its copy.)
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/rovbench/fuzzy";
    if (std::filesystem::exists(installed / "surge.fll", ec)) return installed.string();
  }
  return ROVBENCH_FUZZY_DIR;
}

void CheckFuzzyRuleBase(const std::string& path) { LoadEngine(path); }

FuzzyGains FuzzyGains::Tuned(const Model& model, const std::string& dir) {
  // docs/control.md, "Fuzzy PD tuning rule". The engines' core is command = error + rate (each in
  // units of its scale), so small signals see Kp = output_scale / error_scale and
  // Kd = output_scale / rate_scale. A large error saturates `error`: the vehicle cruises at about
  // rate_scale, then approaches along error_n = -rate_n, a first-order approach with time constant
  // T_a = error_scale / rate_scale. The velocity loop's time constant is T_v = M_ii / Kd, and the
  // linear core's damping ratio is 0.5 sqrt(T_a / T_v) (without the plant's own damping): T_a = 4 T_v
  // makes it critical. Chosen from a sweep of rate_scale in {0.1, 0.2, 0.3}, T_a in {1, 2, 4} s and
  // T_v in {0.25, 0.5, 1} s on the book's task: the fastest set without overshoot or saturation.
  // Integral: Ki = Kp / T_i from a sweep of T_i in {2, 5, 10, 20, 50} s, the largest Ki that keeps the
  // still-water overshoot under 1 % (0.66 %); it removes the 1.27 cm offset a 0.2 m/s current leaves.
  constexpr double kCruise = 0.2;                     // rate_scale [m/s, rad/s]
  constexpr double kVelocityLoop = 0.25;              // T_v [s]
  constexpr double kApproach = 4.0 * kVelocityLoop;   // T_a [s]
  constexpr double kIntegralTime = 10.0 * kApproach;  // Kp / Ki [s]
  constexpr double kMaxCommand = 0.8332;  // the shipped rule bases' largest |command| (PB's centroid)
  const Allocator alloc(model, AllocationMethod::PseudoInverse);
  const VecX& lo = model.vehicle.command_min_V;
  const VecX& hi = model.vehicle.command_max_V;
  FuzzyGains g;
  g.rate_scale = Vec6::Constant(kCruise);
  g.error_scale = Vec6::Constant(kApproach * kCruise);
  g.rule_files = {dir + "/surge.fll", dir + "/sway.fll", dir + "/heave.fll", "", "", dir + "/yaw.fll"};
  for (int i = 0; i < 6; ++i) {
    // The largest pure wrench t e_i with T^+ t e_i within the limits, for either sign of t.
    double bound = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < alloc.inverse().rows(); ++j) {
      const double a = std::abs(alloc.inverse()(j, i));
      if (a > 0.0) bound = std::min(bound, std::min(hi(j), -lo(j)) / a);
    }
    // Half the bound at full command: two degrees of freedom commanding their most at once (the book's
    // diagonal step) stay within the thrusters.
    g.output_scale(i) = std::min(model.M(i, i) * kCruise / kVelocityLoop, bound / 2.0 / kMaxCommand);
    if (!g.rule_files[i].empty()) g.integral_gain(i) = g.output_scale(i) / g.error_scale(i) / kIntegralTime;
  }
  return g;
}

// ---------------------------------------------------------------- FuzzyController

FuzzyController::FuzzyController(const FuzzyGains& gains) : gains_(gains) {
  for (int i = 0; i < 6; ++i) {
    if (gains_.rule_files[i].empty()) continue;
    CheckScale(gains_.integral_gain, "integral_gain", i, true);
    CheckScale(gains_.error_scale, "error_scale", i, false);
    CheckScale(gains_.rate_scale, "rate_scale", i, false);
    CheckScale(gains_.output_scale, "output_scale", i, true);
    dofs_[i].engine = LoadEngine(gains_.rule_files[i]);
    BindVariables(i);
  }
}

FuzzyController::FuzzyController(const FuzzyController& other)
    : gains_(other.gains_),
      integral_(other.integral_),
      hold_integral_(other.hold_integral_),
      unreachable_(other.unreachable_) {
  for (int i = 0; i < 6; ++i) {
    if (!other.dofs_[i].engine) continue;
    dofs_[i].engine.reset(other.dofs_[i].engine->clone());  // a deep copy: rules rebound to the copy
    BindVariables(i);
  }
}

FuzzyController& FuzzyController::operator=(const FuzzyController& other) {
  if (this != &other) *this = FuzzyController(other);
  return *this;
}

FuzzyController::FuzzyController(FuzzyController&&) noexcept = default;
FuzzyController& FuzzyController::operator=(FuzzyController&&) noexcept = default;
FuzzyController::~FuzzyController() = default;

void FuzzyController::BindVariables(int dof) {
  Dof& d = dofs_[dof];
  d.error = d.engine->getInputVariable("error");
  d.rate = d.engine->getInputVariable("rate");
  d.command = d.engine->getOutputVariable("command");
}

bool FuzzyController::controlled(int dof) const {
  return dof >= 0 && dof < 6 && dofs_[dof].engine != nullptr;
}

void FuzzyController::Reset() {
  integral_.setZero();
  hold_integral_ = false;
  unreachable_.setZero();
  for (Dof& d : dofs_) {
    if (d.engine) d.engine->restart();
  }
}

void FuzzyController::OnSaturation(const Vec6& unmet) { hold_integral_ = unmet.squaredNorm() > 1e-18; }

void FuzzyController::OnAllocation(const AllocationResult& a) {
  OnSaturation(a.unmet - a.unreachable);
  unreachable_ = a.unreachable;
}

double FuzzyController::Evaluate(int dof, double error_n, double rate_n, double t) {
  Dof& d = dofs_[dof];
  // std::clamp passes a NaN through; the engine then yields NaN, which the check below reports.
  const double e = std::clamp(error_n, -1.0, 1.0), r = std::clamp(rate_n, -1.0, 1.0);
  const char* reason = nullptr;
  double out = std::numeric_limits<double>::quiet_NaN();
  std::string fl_reason;
  try {
    d.error->setValue(e);
    d.rate->setValue(r);
    d.engine->process();
    out = d.command->getValue();
    // Checked on the aggregate, not on the value: a file's `default:` or `lock-previous:` would
    // otherwise turn "no rule fired" into a silent constant.
    if (d.command->fuzzyOutput()->isEmpty()) reason = "no rule fired";
  } catch (const std::exception& ex) {
    fl_reason = FlReason(ex);
    reason = fl_reason.c_str();
  }
  if (reason == nullptr && !std::isfinite(out)) reason = "non-finite output";
  if (reason != nullptr) {
    const std::string when = std::isfinite(t) ? fmt::format(" at t = {} s", t) : std::string();
    throw RunError(fmt::format("fuzzy controller, {} ({}){}: {} for error = {}, rate = {}", kDofNames[dof],
                               gains_.rule_files[dof], when, reason, e, r));
  }
  return out;
}

double FuzzyController::Surface(int dof, double error_n, double rate_n) {
  if (!controlled(dof)) {
    throw InputError(fmt::format("fuzzy controller: degree of freedom {} has no rule base", dof));
  }
  return Evaluate(dof, error_n, rate_n, std::numeric_limits<double>::quiet_NaN());
}

Vec6 FuzzyController::Update(double t, double dt, const Vec12& x, const Reference& ref) {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Vec6 e = PoseError(ref.eta, eta);
  const control_detail::Attitude att(eta);
  const Mat3 R = att.R();
  const Vec6 e_body = control_detail::BodyRates(att, R, e);
  const Vec6 rate = control_detail::BodyRates(att, R, ref.eta_dot) - nu;
  Vec6 tau = Vec6::Zero();
  Vec6 inc = Vec6::Zero();
  std::array<bool, 6> integrate{};
  for (int i = 0; i < 6; ++i) {
    if (!dofs_[i].engine) continue;
    const double error_n = e_body(i) / gains_.error_scale(i);
    tau(i) = gains_.output_scale(i) * Evaluate(i, error_n, rate(i) / gains_.rate_scale(i), t);
    // Conditional integration: only inside the error band (|error_n| < 1; outside it the engine is
    // saturated in error and the vehicle is still travelling) and while the thrusters deliver the
    // demand. Its share stays within the engine's own scale.
    integrate[i] = gains_.integral_gain(i) != 0.0 && !hold_integral_ && std::abs(error_n) < 1.0;
    if (integrate[i]) inc(i) = dt * e_body(i);
  }
  // The integral acts on tau directly (d tau / d int = diag(Ki)): along a direction a fault made
  // unreachable it stops growing.
  if (!unreachable_.isZero(0.0)) ProjectOutWindup(gains_.integral_gain.cwiseProduct(unreachable_), &inc);
  for (int i = 0; i < 6; ++i) {
    const double ki = gains_.integral_gain(i);
    if (!dofs_[i].engine || ki == 0.0) continue;
    if (integrate[i]) {
      const double bound = gains_.output_scale(i) / ki;
      integral_(i) = std::clamp(integral_(i) + inc(i), -bound, bound);
    }
    tau(i) += ki * integral_(i);
  }
  return tau;
}

}  // namespace rovbench
