// Thruster models: how the thrust of one thruster follows its command (docs/thrusters.md).
//
// The book's thrusters are ideal (Sect. 1.3): thrust = f_T u_bar after saturation, instantly. Real
// thrusters have a steady thrust curve that is not linear (a dead zone around zero, less thrust in
// reverse) and a lag. Each thruster here has
//   - a steady thrust map F_ss(u) [N] of the saturated command u [V]: f_T u (the book), with an
//     optional dead zone and reverse/forward gain ratio, or a tabulated curve (linear interpolation);
//   - dynamics that bring the thrust F to F_ss(u):
//       static        F = F_ss(u)                                       (the book; no state)
//       first-order   F_dot = (F_ss(u) - F) / T_c, |F_dot| <= rate limit (one state: F [N])
//       propeller     n_dot = b (F_ss(u) / c - n|n|),  F = c n|n|      (one state: n [rad/s])
//     The propeller model is the one-state model of Yoerger, Cooke & Slotine (1990), n_dot =
//     a u - b n|n|, thrust = c n|n|, with its drive a u written through the steady map so that its
//     steady thrust equals F_ss(u) exactly; b comes from a time constant at a reference thrust:
//     linearised about n_0, the lag is 1 / (2 b |n_0|), slower near zero thrust, as Yoerger's
//     measurements show.
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/types.h"

namespace rovbench {

struct ThrusterModel {
  enum class Kind { Static, FirstOrder, Propeller };
  Kind kind = Kind::Static;

  // Steady thrust map (every kind).
  double dead_zone_V = 0.0;     ///< |u| <= dead zone gives no thrust; beyond it f_T (u -+ dead zone) [V]
  double reverse_ratio = 1.0;   ///< thrust per volt in reverse / forward (> 0); 1 is symmetric
  std::vector<double> curve_V;  ///< tabulated steady curve: commands [V], strictly increasing (>= 2)
  std::vector<double> curve_N;  ///< thrust at each command [N]; replaces f_T, dead zone and ratio

  // Dynamics.
  double time_constant_s = 0.0;          ///< first-order: T_c; propeller: the lag at reference_thrust_N [s]
  double rate_limit_N_s = 0.0;           ///< first-order: the largest |F_dot| [N/s]; 0 means none
  double thrust_coefficient_N_s2 = 0.0;  ///< propeller: c in F = c n|n| [N s^2/rad^2]
  double reference_thrust_N = 0.0;       ///< propeller: where time_constant_s holds [N] (> 0)

  /// One plant state (first-order, propeller) or none (static).
  bool HasState() const { return kind != Kind::Static; }
  /// Static with the plain linear map f_T u: the book's thruster.
  bool IsIdeal() const {
    return kind == Kind::Static && dead_zone_V == 0.0 && reverse_ratio == 1.0 && curve_V.empty();
  }
};

/// "static", "first-order", "propeller".
const char* ThrusterKindName(ThrusterModel::Kind k);

/// The steady thrust F_ss(u) [N] of a saturated command u [V] for a thruster of gain f_T [N/V].
double SteadyThrust(const ThrusterModel& m, double gain_N_per_V, double command_V);

/// The propeller model's b [1/rad] from its time constant and reference thrust:
/// b = 1 / (2 T_c n_ref), n_ref = sqrt(F_ref / c).
double PropellerDrag(const ThrusterModel& m);

/// The thruster's state when its thrust is F [N] (first-order: F; propeller: n with c n|n| = F).
double ThrusterStateForThrust(const ThrusterModel& m, double thrust_N);
/// The thrust of a thruster with state s (first-order: s; propeller: c s|s|) [N].
double ThrustFromState(const ThrusterModel& m, double state);
/// d(state)/dt for steady thrust target F_ss [N].
double ThrusterStateRate(const ThrusterModel& m, double state, double steady_thrust_N);

/// InputError "source: key: ..." for a bad model (negative or zero time constant where one is
/// needed, a curve that does not increase, non-finite numbers). `key` names the thruster, e.g.
/// "thrusters.dynamics[3]".
void ValidateThrusterModel(const ThrusterModel& m, const std::string& source, const std::string& key);

}  // namespace rovbench
