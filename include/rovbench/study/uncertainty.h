// Parameter uncertainty for Monte Carlo robustness studies (docs/montecarlo.md): a distribution per
// uncertain parameter of the vehicle and the closed-loop scenario, and the draw of one perturbed
// vehicle and scenario from a seeded generator.
//
// Why: the book identifies the added mass and damping of the benchmark ROV with errors of 8-28 %
// (Tables 3.9-3.10), so a controller tuned on the nominal model meets a different vehicle in the
// water. The default description puts +-30 % (uniform) on every such coefficient.
//
// Parameters (SI units, body-frame diagonal entries [u v w p q r] of the vehicle's matrices):
//   added_mass.u ... added_mass.r                M_A(i,i)  [kg] (u v w), [kg m^2] (p q r)
//   linear_damping.u ... linear_damping.r        D_L(i,i)  [N s/m], [N m s/rad]
//   quadratic_damping.u ... quadratic_damping.r  D_Q(i,i)  [N s^2/m^2], [N m s^2/rad^2]
//   added_mass, linear_damping, quadratic_damping  (groups) every nonzero diagonal entry of that matrix
//   current.speed_m_s        horizontal speed of the earth-fixed current [m/s]
//   current.direction_rad    the direction the current flows towards, from north towards east [rad]
//                            (current_ned = speed [cos, sin] in the north-east plane; down kept)
//   initial_state.x ... initial_state.r  entries of the initial state [m, rad, m/s, rad/s]
//   thrusters.time_constant_s  the lag of the first thruster with one (thrusters.dynamics); every
//                              lagging thruster's time constant is scaled by the same factor [s]
//   tether.length_m            the tether's unstretched length [m] (a scenario with a tether)
//   current.time_constant_s    a Gauss-Markov current speed's time constant [s]
// With a Gauss-Markov current, current.speed_m_s and current.direction_rad are its processes'
// means (the start moves with them).
//
// A parameter's value is  centre + spread * d  (absolute)  or  centre * (1 + spread * d)  (relative),
// where centre is the nominal value (or the spec's `centre`) and d a unit draw:
//   uniform           d ~ U(-1, 1)        (spread is the half-width)
//   normal            d ~ N(0, 1)         (spread is the standard deviation)
//   truncated normal  d ~ N(0, 1) restricted to [-k, k], k = truncate_sigmas
//
// Physical bounds: added mass, damping and current speed are >= 0. A bounded distribution (uniform,
// truncated normal) whose support leaves [0, inf) is rejected up front (ResolveUncertainty throws).
// A normal draw that falls below 0 rejects the sample (DrawnSample::rejection says which parameter);
// it is never clipped, so the accepted samples follow the normal restricted to the physical range.
// Use a truncated normal to avoid rejections.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rovbench/common/random.h"
#include "rovbench/model/vehicle.h"
#include "rovbench/sim/closed_loop.h"

namespace rovbench {

enum class DistributionKind { Uniform, Normal, TruncatedNormal };
enum class SpreadKind {
  Relative,  ///< spread is a fraction of the centre: value = centre (1 + spread d)
  Absolute,  ///< spread is in the parameter's unit: value = centre + spread d
};

struct Distribution {
  DistributionKind kind = DistributionKind::Uniform;
  SpreadKind spread_kind = SpreadKind::Relative;
  double spread = 0.0;           ///< half-width (uniform) or standard deviation (normals), >= 0
  double truncate_sigmas = 2.0;  ///< truncated normal: d is restricted to [-k, k], 0 < k <= 10
  /// The value the spread is applied around; empty means the nominal value (from the vehicle or the
  /// scenario). E.g. a current speed of 0.2 +- 0.05 m/s on a still-water scenario.
  std::optional<double> centre;
};

/// One entry of an uncertainty description: a parameter name (see the list above) or a group.
struct UncertainParameter {
  std::string name;
  Distribution distribution;
  std::string where;  ///< "file:line" for messages; empty for specs built in code
};

/// Entries for individual parameters override a group's entry for that parameter, whatever the order.
struct UncertaintySpec {
  std::vector<UncertainParameter> parameters;
};

/// +-30 % uniform (relative) on every nonzero added-mass and linear and quadratic damping diagonal
/// entry (the three groups): 13 coefficients on the benchmark ROV.
UncertaintySpec DefaultUncertainty();

/// Every parameter and group name the spec accepts, in the canonical order (groups first).
std::vector<std::string> UncertaintyParameterNames();

/// What a parameter is: its target in the vehicle or scenario, resolved against the nominal ones.
struct ResolvedParameter {
  enum class Target {
    AddedMass,
    LinearDamping,
    QuadraticDamping,
    CurrentSpeed,
    CurrentDirection,
    InitialState,
    ThrusterTimeConstant,
    TetherLength,
    CurrentTimeConstant
  };
  std::string name;  ///< individual name, e.g. "added_mass.u" (a group is expanded)
  std::string unit;  ///< SI unit of the value, e.g. "kg"
  Target target = Target::AddedMass;
  int index = 0;       ///< DOF 0..5 (matrices) or state 0..11 (initial state); 0 otherwise
  double nominal = 0;  ///< the value in the nominal vehicle or scenario
  double centre = 0;   ///< what the distribution is centred on (nominal unless the spec says)
  Distribution distribution;
  double lower_bound = 0.0;  ///< physical lower bound (0, or -inf where there is none)
};

/// The spec's parameters in canonical order (added mass u..r, linear damping u..r, quadratic damping
/// u..r, current speed, current direction, initial state x..r), so that the order of the entries in a
/// file does not change the draws. InputError ("where: name: why") for an unknown name, a parameter
/// given twice, a negative or non-finite spread, truncate_sigmas outside (0, 10], a centre on a group,
/// a relative spread on an angle or on a zero centre (it would change nothing), or a bounded support
/// that leaves the physical range.
std::vector<ResolvedParameter> ResolveUncertainty(const UncertaintySpec& spec, const Vehicle& nominal_vehicle,
                                                  const ClosedLoopScenario& nominal_scenario);

/// One drawn sample.
struct DrawnSample {
  Vehicle vehicle;              ///< the nominal vehicle with the drawn entries
  ClosedLoopScenario scenario;  ///< the nominal scenario with the drawn current and initial state
  std::vector<double> values;   ///< the drawn value of each resolved parameter, in order
  /// Empty, or why the draw is unusable (a normal draw below a physical bound); then `vehicle` and
  /// `scenario` must not be run. ValidateVehicle is not called here: the caller builds the model.
  std::string rejection;
};

/// Draws every parameter from `rng`, taking exactly one 64-bit output per parameter in order. The
/// unit draws are computed here by inverse CDF, not by <random>'s distributions, whose algorithms
/// the standard leaves to the library: uniform draws are then identical everywhere, normal ones up
/// to the last-ulp rounding of the platform's log, exp and erfc.
DrawnSample Draw(const std::vector<ResolvedParameter>& parameters, const Vehicle& nominal_vehicle,
                 const ClosedLoopScenario& nominal_scenario, std::mt19937_64& rng);
/// ResolveUncertainty, then Draw.
DrawnSample Draw(const UncertaintySpec& spec, const Vehicle& nominal_vehicle,
                 const ClosedLoopScenario& nominal_scenario, std::mt19937_64& rng);

/// The unit draw d of a distribution from one uniform u in (0, 1): 2u - 1 (uniform), Phi^-1(u)
/// (normal), or the inverse CDF of the normal truncated to [-k, k]. Exposed for the tests.
double UnitDraw(const Distribution& d, double u);
/// The seed of sample `index` of a study with seed `study_seed`: the (index + 1)-th output of a
/// SplitMix64 generator started at `study_seed` (Steele, Lea & Flood 2014; Vigna's reference code),
///   z = study_seed + (index + 1) * 0x9E3779B97F4A7C15 (mod 2^64),
///   z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9; z = (z ^ (z >> 27)) * 0x94D049BB133111EB; z ^ (z >> 31).
/// It depends on nothing else (not the thread, not the range being run), so any chunk of a study
/// reproduces the same samples. The sample's std::mt19937_64 is seeded with it.
std::uint64_t SampleSeed(std::uint64_t study_seed, std::uint64_t index);

}  // namespace rovbench
