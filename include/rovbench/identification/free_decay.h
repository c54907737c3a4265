// Free-decay identification (book Sects. 3.2-3.3, Eqs. 3.4-3.5): a one-degree-of-freedom oscillation
// or decay is fitted by simulating the model and minimising the output error, the approach the book
// cites from Gartner et al., which avoids differentiating noisy displacements.
//
//   (m + m_a) x_ddot + D_L x_dot + D_Q |x_dot| x_dot + k x = 0
//
// x is the displacement [m] or angle [rad] of one degree of freedom; m the rigid-body mass or
// inertia [kg, kg m^2] and k the stiffness of the rig's spring or of the restoring moment [N/m,
// N m/rad], both known. The added mass m_a [kg, kg m^2], the linear and quadratic damping D_L [N s/m,
// N m s/rad] and D_Q [N s^2/m^2, N m s^2/rad^2], and the initial displacement and velocity are
// estimated by Levenberg-Marquardt (Eigen's MINPACK port) with the exact Jacobian of the simulated
// response (forward sensitivities by automatic differentiation through the RK4 steps).
#pragma once

#include <string>

#include "rovbench/model/types.h"

namespace rovbench {

struct FreeDecayRig {
  double inertia = 0.0;    ///< m, rigid-body mass or inertia [kg, kg m^2] (> 0)
  double stiffness = 0.0;  ///< k [N/m, N m/rad] (>= 0). With k = 0 the decay fixes only D / (m + m_a),
                           ///< so the added mass is held at FreeDecayGuess::added_mass (known).
};

/// Starting values (and, for the added mass when k = 0, the known value).
struct FreeDecayGuess {
  double added_mass = 0.0, linear_damping = 1.0, quadratic_damping = 1.0;
  bool fit_linear = true, fit_quadratic = true;  ///< false: hold that term at its guess
};

struct FreeDecayEstimate {
  double added_mass = 0.0, linear_damping = 0.0, quadratic_damping = 0.0;  ///< (units above)
  double x0 = 0.0, v0 = 0.0;                                               ///< fitted initial state
  /// Standard deviations from sigma^2 (J'J)^-1 with sigma^2 the residual variance; 0 for a held term.
  double added_mass_std = 0.0, linear_damping_std = 0.0, quadratic_damping_std = 0.0;
  double rms_residual = 0.0;  ///< [m, rad]
  int iterations = 0;
  std::string status;  ///< Levenberg-Marquardt's stopping reason
  VecX predicted;      ///< the fitted model's x at the data times
};

/// The model's response x(t) at times t (starting at t(0)) from x0, v0, RK4 with `substeps` steps
/// per data interval.
VecX SimulateFreeDecay(const VecX& t, const FreeDecayRig& rig, double added_mass, double linear_damping,
                       double quadratic_damping, double x0, double v0, int substeps = 4);

/// Fits the model to measured x(t) (strictly increasing t, at least 10 samples, finite). InputError for
/// bad data or a bad rig; RunError if the fit does not converge to a finite, physical (m + m_a > 0) point.
FreeDecayEstimate FitFreeDecay(const VecX& t, const VecX& x, const FreeDecayRig& rig,
                               const FreeDecayGuess& guess);

}  // namespace rovbench
