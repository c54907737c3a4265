// Ocean currents that vary in time and with depth (docs/environment.md).
//
// The book's current is constant in the earth frame. Here the current at the vehicle is
//   v_c(t, z) = V_c(t) f(z) [cos beta_c(t), sin beta_c(t), 0]   (NED, horizontal)     (1)
// with
//   - V_c, beta_c either constant (the earth-fixed current_ned_m_s of the Environment) or each a
//     first-order Gauss-Markov process (Fossen 2011, Sect. 8.3):
//       x_dot = -(x - mean) / T + w,  E[w(t) w(s)] = q^2 delta(t - s),  min <= x <= max,
//     sampled exactly on knots every step_s seconds (x_{k+1} = mean + e^{-h/T} (x_k - mean) +
//     q sqrt(T (1 - e^{-2h/T}) / 2) n_k, n_k ~ N(0, 1) from a seeded NormalGenerator, then clipped
//     to the limits as Fossen's integrator limiting does) and linear between knots, so that v_c is
//     continuous and the integrator sees a smooth current inside each knot interval;
//   - f(z) a depth profile: a table of factors over depth, linear between rows, the end rows held
//     (two rows give a linear profile); absent, f = 1.
// The model's relative-velocity terms need the current's rate as the vehicle sees it,
//   v_c_dot = dv_c/dt + dv_c/dz z_dot,                                                     (2)
// which CurrentField::At returns with the velocity (model/dynamics.h StateDerivative).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rovbench/common/random.h"
#include "rovbench/model/types.h"

namespace rovbench {

/// A first-order Gauss-Markov process with limits (Fossen 2011 Sect. 8.3, with a mean).
struct GaussMarkovProcess {
  double mean = 0.0;             ///< the value it reverts to [m/s or rad]
  double time_constant_s = 1.0;  ///< T > 0 [s]
  double noise_intensity = 0.0;  ///< q >= 0: the white noise's intensity [unit/sqrt(s)]
  double min = -1e300;           ///< lower limit [unit]
  double max = 1e300;            ///< upper limit [unit]
  double initial = 0.0;          ///< value at t = 0 [unit], within the limits
};

/// What varies, on top of Environment::current_ned_m_s.
struct CurrentVariation {
  /// Gauss-Markov speed V_c [m/s] and direction beta_c [rad, from north towards east]; when off, the
  /// constant current_ned_m_s holds (times the depth profile).
  bool gauss_markov = false;
  GaussMarkovProcess speed;
  GaussMarkovProcess direction;
  double step_s = 1.0;     ///< knot spacing of the sampled processes [s] (> 0)
  std::uint64_t seed = 1;  ///< seed of the processes' noise (speed, then direction, knot by knot)
  std::vector<double> profile_depth_m;  ///< depth profile: strictly increasing depths [m] (empty: none)
  std::vector<double> profile_factor;   ///< speed factor f at each depth (>= 0)

  bool Active() const { return gauss_markov || !profile_depth_m.empty(); }
};

/// InputError "source: current.<key>: ..." naming the bad field and its unit.
void ValidateCurrentVariation(const CurrentVariation& c, const std::string& source);

/// The current of Eq. (1) for one run. Knots of the Gauss-Markov processes are drawn lazily, in
/// order, as later times are asked for, so that a run of any length (live runs have none) gets the
/// same realisation for the same seed whatever the query pattern. Not thread-safe (one per plant).
class CurrentField {
 public:
  CurrentField(const Vec3& constant_ned, const CurrentVariation& variation);

  /// v_c [m/s, NED] at time t [s] and depth z [m], and its rate along the path (2) [m/s^2, NED]
  /// for a depth rate z_dot [m/s]. t < 0 is taken as 0.
  void At(double t, double z, double z_dot, Vec3* velocity, Vec3* rate);

  /// Speed V_c and direction beta_c at t (the constant current's when not Gauss-Markov).
  double Speed(double t);
  double Direction(double t);

 private:
  void Extend(std::size_t knots);
  double Profile(double z, double* slope) const;

  Vec3 constant_;
  CurrentVariation v_;
  // Seeding std::mt19937_64 fills 312 words (about 0.5 us): only a Gauss-Markov current pays it,
  // not every plant constructed (BM_Rk4Step builds one per 0.01 s step).
  std::optional<NormalGenerator> normal_;
  std::vector<double> speed_, direction_;  // knot values
  double decay_ = 0.0;                     // e^{-h/T} of speed, direction
  double decay_dir_ = 0.0;
  double kick_ = 0.0, kick_dir_ = 0.0;  // standard deviation of the knot-to-knot innovation
};

}  // namespace rovbench
