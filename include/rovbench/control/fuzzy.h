// Fuzzy PD control (the book's Sect. 4.8 is missing from the text; a standard design, docs/control.md):
// one normalised Mamdani engine per controlled body degree of freedom, each a fuzzylite rule base
// (.fll) read at construction, so that rule bases can be read, edited and swapped without
// recompiling. The shipped ones are data/fuzzy/{surge,sway,heave,yaw}.fll.
//
// fuzzylite stays out of this header: callers need neither its headers nor its include path.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "rovbench/control/controller.h"

namespace fl {
class Engine;
class InputVariable;
class OutputVariable;
}  // namespace fl

namespace rovbench {

/// The directory of the shipped rule bases: the environment variable ROVBENCH_FUZZY_DIR when it is set
/// and not empty; else PREFIX/share/rovbench/fuzzy when the running program is PREFIX/bin/... and that
/// exists (an installed rovbench); else the compile-time ROVBENCH_FUZZY_DIR (the source tree's
/// data/fuzzy).
std::string DefaultFuzzyDir();

/// Reads and checks one rule base without building a controller. InputError naming the file and the
/// reason when it cannot be read, is not valid fuzzylite FLL (including a rule that does not parse, which
/// fuzzylite itself would only drop), the engine is not ready (fuzzylite's isReady), it lacks the input
/// variables `error` and `rate` or the output variable `command`, has any other variable, a variable's
/// range is not exactly [-1, 1], or no rule is enabled.
void CheckFuzzyRuleBase(const std::string& path);

/// Gains, per body degree of freedom (u, v, w, p, q, r). A degree of freedom is controlled when its
/// rule file is not empty; the others get zero output.
struct FuzzyGains {
  Vec6 error_scale = Vec6::Zero();   ///< body-frame error per unit of `error` [m, rad]
  Vec6 rate_scale = Vec6::Zero();    ///< body velocity error per unit of `rate` [m/s, rad/s]
  Vec6 output_scale = Vec6::Zero();  ///< force or moment per unit of `command` [N, N m]
  /// A crisp integral term outside the engines, tau_i += integral_gain_i * int e_body_i dt
  /// [N/(m s), N m/(rad s)]; 0 switches it off (the struct's default; Tuned sets Kp / 10 s). Anti-windup:
  /// it integrates only while |error_i| < 1 (normalised) and the allocation meets the demand, and
  /// |integral_gain_i * int e_body_i dt| <= output_scale_i.
  Vec6 integral_gain = Vec6::Zero();
  /// The .fll file of each degree of freedom, used as given (a relative path is relative to the working
  /// directory); "" for an uncontrolled one.
  std::array<std::string, 6> rule_files;

  /// The default set for `model` (docs/control.md gives the rule): surge, sway, heave and yaw from
  /// `dir`'s surge.fll, sway.fll, heave.fll and yaw.fll; roll and pitch uncontrolled (the benchmark
  /// vehicle is self-righting: its centre of buoyancy is 0.397 m above its centre of gravity).
  /// rate_scale = 0.2 m/s (rad/s), about the cruise speed of a large step; error_scale = T_a rate_scale
  /// with the approach time constant T_a = 1 s; output_scale_i = min(M_ii rate_scale / T_v, c_i), a
  /// velocity loop of time constant T_v = 0.25 s (T_a = 4 T_v: critical damping of the engines' linear
  /// core), capped at c_i = b_i / (2 x 0.8332) so that two degrees of freedom at full command stay within
  /// the thrusters (b_i: the largest pure wrench in that degree of freedom that the pseudoinverse
  /// allocation delivers within the command limits; 0.8332: the rule bases' largest output);
  /// integral_gain = Kp / 10 s with Kp = output_scale / error_scale.
  /// Benchmark: output_scale = 76.3 N, 102.7 N, 130.8 N (capped), 5.59 N m.
  static FuzzyGains Tuned(const Model& model, const std::string& dir = DefaultFuzzyDir());
};

/// Fuzzy PD controller: for each controlled degree of freedom i,
///   error_i = (J(eta)^-1 PoseError(eta_d, eta))_i / error_scale_i,
///   rate_i  = (J(eta)^-1 eta_d_dot - nu)_i / rate_scale_i          (= -nu_i / rate_scale_i at a set-point),
/// both clamped to [-1, 1];  tau_i = output_scale_i * engine_i(error_i, rate_i) [+ the integral term].
/// J^-1 is the body-frame rotation R^T for position and T_theta^-1 for the angles (Eq. 4.13).
///
/// Each instance owns its engines (a copy clones them): instances share no mutable state and may run on
/// different threads; one instance must not be updated from two threads at once.
class FuzzyController : public Controller {
 public:
  /// Loads every non-empty rule file. InputError naming the file and the reason for a bad rule base
  /// (CheckFuzzyRuleBase), and naming the gain for a controlled degree of freedom's error or rate scale
  /// that is not finite and positive, or an output scale or integral gain that is not finite and
  /// non-negative. The gains of uncontrolled degrees of freedom are not used.
  explicit FuzzyController(const FuzzyGains& gains);
  FuzzyController(const FuzzyController& other);
  FuzzyController& operator=(const FuzzyController& other);
  FuzzyController(FuzzyController&&) noexcept;
  FuzzyController& operator=(FuzzyController&&) noexcept;
  ~FuzzyController() override;

  std::string name() const override { return "fuzzy"; }
  /// Clears the integral and the engines' stored values.
  void Reset() override;
  /// The body wrench [N, N m]. RunError naming the degree of freedom, the file, t and the normalised
  /// inputs when no rule fires or an engine's output is not finite: such a value never leaves here.
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  /// Holds the integral while the allocation leaves a wrench unmet (conditional integration).
  void OnSaturation(const Vec6& unmet) override;
  /// Stops the integral while the limits leave a wrench unmet; along what a fault made unreachable,
  /// only its growth (ProjectOutWindup).
  void OnAllocation(const AllocationResult& a) override;

  /// One engine's normalised map: `command` for `error` = error_n and `rate` = rate_n, each clamped to
  /// [-1, 1] as in Update. InputError if `dof` (0..5) has no rule base; RunError as in Update.
  double Surface(int dof, double error_n, double rate_n);

  const FuzzyGains& gains() const { return gains_; }
  bool controlled(int dof) const;

 private:
  struct Dof {
    std::unique_ptr<fl::Engine> engine;
    fl::InputVariable* error = nullptr;
    fl::InputVariable* rate = nullptr;
    fl::OutputVariable* command = nullptr;
  };
  /// Evaluates dof's engine on clamped inputs; `t` only for the message (NaN: not in a run).
  double Evaluate(int dof, double error_n, double rate_n, double t);
  void BindVariables(int dof);

  FuzzyGains gains_;
  std::array<Dof, 6> dofs_;
  Vec6 integral_ = Vec6::Zero();  ///< int e_body dt [m s, rad s]
  bool hold_integral_ = false;
  Vec6 unreachable_ = Vec6::Zero();
};

}  // namespace rovbench
