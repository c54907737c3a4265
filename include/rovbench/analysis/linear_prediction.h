// A linear model of the vehicle as a prediction of the full nonlinear state x = [eta; nu] (12:
// x y z phi theta psi [m, rad], u v w p q r [m/s, rad/s]): how an operating point of the full model
// maps onto the linear model's own states, and its response mapped back, for setting it against a
// nonlinear simulation (the book's Fig. 4.2).
//
// The two kinds of linearize.h differ in what their states are: the book's frozen models
// (Sects. 1.7, 4.1) have absolute states, nu (6-state, Eq. 4.2) or [nu; eta] (12-state, Eq. 1.102),
// and depend on the operating point only through u_o, v_o, w_o, r_o and psi_o; an exact
// linearisation (full or reduced, Sects. 1.5-1.6) has the deviations from the operating point
// (x0, u0) as its states and inputs, with the constant term f(x0, u0).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "rovbench/analysis/linearize.h"
#include "rovbench/analysis/state_space.h"
#include "rovbench/model/dynamics.h"
#include "rovbench/model/reduced_models.h"

namespace rovbench {

struct LinearPrediction {
  StateSpace ss;
  std::vector<int> full_index;  ///< full-state row (0..11) of each linear state
  bool deviation = false;       ///< true: states and inputs are deviations from x0 and u0 (exact)
  Vec12 x0 = Vec12::Zero();     ///< the operating point as a full state
  VecX x_lin0;                  ///< the linear state at x0
  VecX affine;                  ///< c of x_dot = A x + B u + c: f(x0, u0) (exact), 0 (book)
  VecX u0;                      ///< the commands of the operating point [V] (n); 0 for the book's
};

/// The state names that set a frozen model's operating point: u, v, w, r, psi (BookOperatingPoint).
/// Throws InputError "context: the book's frozen model takes u, v, w, r and psi, not 'name'" for
/// the first other one in `names` (full-state names, kStateNames).
void RequireBookOperatingPointStates(const std::set<std::string>& names, const std::string& context);

/// The states of `names` that a plane's frozen Coriolis matrix does not see, in `names`' order: v and r
/// for the vertical plane (Eq. 1.98, built from u_o and w_o), w for the horizontal one (Eq. 1.103,
/// from u_o, v_o and r_o). A value given for one of them would be dropped unseen.
std::vector<std::string> StatesOutsideBookPlane(BookPlane plane, const std::set<std::string>& names);

/// u_o, v_o, w_o, r_o, psi_o of a full state [eta; nu].
BookOperatingPoint BookOperatingPointOf(const Vec12& x0);

/// The book's frozen model about x0 (BookOperatingPointOf) with `states` 6 (BookVelocityModel,
/// states nu) or 12 (BookPlaneModel, states [nu; eta]). InputError for another state count.
LinearPrediction BookLinearPrediction(const Model& model, BookPlane plane, int states, const Vec12& x0);

/// The exact linearisation of the full model about (x0, u0 [V], n) in still water (LinearizeFull).
LinearPrediction ExactLinearPrediction(const Model& model, const Vec12& x0, const VecX& u0);

/// The exact linearisation of a reduced model about x0's in-plane entries (RestrictState) and u0
/// (LinearizeReduced). The out-of-plane entries of x0 do not enter: RequireReducedStates says when
/// an operating point sets them.
LinearPrediction ExactLinearPrediction(const ReducedModel& rm, const Vec12& x0, const VecX& u0);

/// The full states (12 x N) the linear model predicts at the times t (N, increasing, t(0) >= 0)
/// from its operating point with the commands held at u [V] (n) (LinearStateResponse, exact for a
/// constant input). Rows of states the linear model does not have are NaN; deviations are added to
/// x0. InputError when u does not have one entry per input.
MatX PredictFullState(const LinearPrediction& prediction, const VecX& u, const VecX& t);

}  // namespace rovbench
