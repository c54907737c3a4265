// The estimators of methods.h and free_decay.h applied to a record and a vehicle: what turns a
// tank test's record into the inputs of a fit, what the vehicle itself predicts for the test, and
// what an identified model may hold. SI units; degrees of freedom are indices 0..5 (u v w p q r).
//
//   Sect. 3.6.4.2  IsSteadyRateRecord, SteadyRatePoints   (Eq. 3.26, Figs. 3.22-3.23)
//   Sects. 3.2-3.3 RestoringStiffness                     (the free decay's spring, Eqs. 3.4-3.5)
//                  SteadySpeed                            (the steady state of D_L s + D_Q |s| s = F)
//                  ClampNegativeDamping                   (an identified damping that adds energy)
#pragma once

#include <map>
#include <vector>

#include "rovbench/identification/experiments.h"
#include "rovbench/identification/records.h"
#include "rovbench/model/types.h"
#include "rovbench/model/vehicle.h"

namespace rovbench {

// ---------------------------------------------------------------------------------------------
// Yaw steady-state records (Sect. 3.6.4.2)

/// True when the record is the steady-state test of Fig. 3.22: three or more runs (the fewest
/// FitYawSteadyState takes: two coefficients and a residual), each of constant commands and longer
/// than `window_s` [s], so that each gives one point of Fig. 3.23.
bool IsSteadyRateRecord(const IdentificationData& d, const RecordRuns& runs, double window_s);

/// One point of the steady-state fit of Eq. 3.26: a run's settled yaw rate and the moment that
/// held it.
struct SteadyRatePoint {
  double rate = 0.0;        ///< mean r over the run's last window (TailBegin) [rad/s]
  double moment = 0.0;      ///< N of the run [N m]: constant, as the commands are
  double rate_range = 0.0;  ///< max - min of r over that window [rad/s]: what is left unsettled
};

/// One SteadyRatePoint per run, in order, from the yaw rate `rate` [rad/s] and the recorded moment
/// `moment` [N m] (RecordedWrench(model, d, 5)), one entry per sample of `d`. The rate of each is
/// averaged over its last `window_s` [s]. InputError naming d.source for a run whose commands change
/// or that lasts no longer than window_s, a non-positive window, or sizes that differ from d's.
std::vector<SteadyRatePoint> SteadyRatePoints(const IdentificationData& d, const RecordRuns& runs,
                                              const VecX& rate, const VecX& moment, double window_s);

// ---------------------------------------------------------------------------------------------
// The vehicle's own terms

/// The spring a free decay of `dof` has without a rig [N m/rad]: for roll and pitch the hydrostatic
/// restoring moment per radian at small angles, z_G W - z_B B (the diagonal of dg/deta, Eq. 1.99);
/// 0 for the translations and yaw, and 0 where that moment would overturn the vehicle (z_G W < z_B B).
double RestoringStiffness(const Vehicle& vehicle, int dof);

/// The steady speed [m/s, rad/s] that the vehicle's diagonal damping of `dof` gives under a constant
/// force or moment `force` [N, N m]: the root of D_L s + D_Q |s| s = F with the sign of F.
/// Infinity when the vehicle has no damping in `dof` (D_Q <= 0 and D_L <= 0).
double SteadySpeed(const Vehicle& vehicle, int dof, double force);

// ---------------------------------------------------------------------------------------------
// Identified damping

/// A damping estimate that ClampNegativeDamping set to 0.
struct ClampedDamping {
  int dof = 0;            ///< 0..5, u..r
  double estimate = 0.0;  ///< the estimate it replaced (< 0)
};

/// A damping below zero adds energy, so it describes no vehicle: it is what a true value of 0 (or
/// a small model error) looks like through noise, and a patched vehicle must hold 0 there. Sets each
/// negative entry of `damping` (DOF index -> estimate [SI]) to 0 and returns those, in DOF order.
std::vector<ClampedDamping> ClampNegativeDamping(std::map<int, double>* damping);

}  // namespace rovbench
