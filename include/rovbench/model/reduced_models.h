// The book's reduced models (Sects. 1.5-1.6), each with its own state:
//   station keeping (Eqs. 1.47-1.61): eta_s = [x y z psi],   nu_s = [u v w r]
//   horizontal plane (Eqs. 1.62-1.70): eta_h = [x y psi],    nu_h = [u v r]
//   vertical plane   (Eqs. 1.71-1.79): eta_v = [x z theta],  nu_v = [u w q]
// State x = [eta_r; nu_r] (2k entries). The out-of-plane velocities and angles are held at zero
// (for the vertical plane psi = 0 too, so the plane is x-z): M_r nu_r_dot = f_r, the in-plane rows
// of the full model's forces with the out-of-plane degrees of freedom constrained. The forces
// are the full model's terms (C_RB + C_A from Fossen's Thm. 3.2, D_L + D_Q|nu|, g), so the book's
// scalar equations appear with quadratic damping added; M_r is the in-plane block of M.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "rovbench/model/dynamics.h"

namespace rovbench {

enum class Plane { StationKeeping, Horizontal, Vertical };

struct ReducedModel {
  Plane plane;
  std::string name;                      ///< "station-keeping", "horizontal" or "vertical"
  std::vector<int> dofs;                 ///< indices of the kept entries of nu (and of eta) in the full model
  std::vector<std::string> state_names;  ///< 2k names, e.g. x y psi u v r
  MatX M;                                ///< k x k in-plane block of M = M_RB + M_A
  MatX M_inv;                            ///< its inverse
  MatX thrust_map;                       ///< k x n: in-plane rows of T F_T [N/V, N m/V]
  const Model* full = nullptr;           ///< the full model the forces come from (must outlive this)

  int dof_count() const { return static_cast<int>(dofs.size()); }
};

/// Builds the reduced model of `plane` from a full model (kept by pointer: it must outlive the
/// reduced model).
ReducedModel MakeReducedModel(const Model& full, Plane plane);
ReducedModel MakeReducedModel(Model&&, Plane) = delete;  // the result points to `full`

/// Parses "station-keeping", "horizontal" or "vertical"; throws InputError otherwise.
Plane ParsePlane(const std::string& name);

/// Embeds a reduced state (2k) in the full 12-state (out-of-plane entries zero).
Vec12 EmbedState(const ReducedModel& rm, const VecX& x_reduced);
/// The in-plane entries (2k) of a full 12-state.
VecX RestrictState(const ReducedModel& rm, const Vec12& x_full);

/// The full-state row (0..11 of [eta; nu]) of each reduced state, in the reduced state's order:
/// the dofs, then 6 + the dofs (2k), so that RestrictState(rm, x)(i) = x(FullStateIndex(rm)[i]).
std::vector<int> FullStateIndex(const ReducedModel& rm);

/// An operating point of the full model can set only the states the reduced model keeps: the
/// others are held at zero (the header above), so a value given for one would be dropped unseen.
/// Throws InputError "context: 'name' is not a state of the NAME model (x, y, ...)" for the first of
/// `names` (full-state names, kStateNames) that is not in rm.state_names.
void RequireReducedStates(const ReducedModel& rm, const std::set<std::string>& names,
                          const std::string& context);

/// x_r_dot for a reduced state (2k) and an in-plane wrench tau_r (k) [N, N m]; still water.
/// Templated on the scalar (instantiated for double and AutoDiffScalar<VectorXd>).
template <typename S>
Eigen::Matrix<S, Eigen::Dynamic, 1> ReducedDerivative(const ReducedModel& rm,
                                                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& x_reduced,
                                                      const Eigen::Matrix<S, Eigen::Dynamic, 1>& tau_reduced);
inline VecX ReducedDerivative(const ReducedModel& rm, const VecX& x_reduced, const VecX& tau_reduced) {
  return ReducedDerivative<double>(rm, x_reduced, tau_reduced);
}

}  // namespace rovbench
