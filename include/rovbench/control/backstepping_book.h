// The book's backstepping controller (Chin & Lau 2020, Sect. 4.4, Eqs. 4.16-4.33) as printed.
//
// Inner laws. For each controlled body degree of freedom the book takes the velocity error
// (u~ = u_d - u, ... [m/s, rad/s]), a virtual control alpha = K e, the virtual state z = e - alpha and
// the Lyapunov functions of Eqs. 4.17, 4.21, and ends with a body force or moment that is a fraction
// over the error itself. With the book's (negative) added-mass derivatives X_udot = -M_A(0,0),
// Y_vdot = -M_A(1,1), Z_wdot = -M_A(2,2), M_qdot = -M_A(4,4), N_rdot = -M_A(5,5) (this code stores
// M_A = -diag(X_udot, ...) positive, vehicle.h), m the mass and I_y, I_z the inertia about the origin:
//
//   station keeping (Sect. 4.4.1, the book's simulation Sect. 4.4.4): surge, sway, heave, yaw
//     X = (m - X_udot)(1 + Y_vdot v~ r~) / [u~ (m - X_udot + 1 - 2K_u + K_u^2)]        (4.23)
//     Y = (m - Y_vdot)(1 + m u~ r~)      / [v~ (m - Y_vdot + 1 - 2K_v + K_v^2)]        (4.25)
//     Z = (m - Z_wdot)                   / [w~ (m - Z_wdot + 1 - 2K_w + K_w^2)]        (4.26)
//     N = (I_z - N_rdot)(1 + X_udot u~ v~) / [r~ (I_z - N_rdot + 1 - 2K_r + K_r^2)]    (4.27)
//   horizontal plane (Sect. 4.4.2): surge (4.28) = (4.23), yaw (4.30) = (4.27), and
//     Y = (m - Y_vdot)(1 + m u~ v~)      / [v~ (m - Y_vdot + 1 - 2K_v + K_v^2)]        (4.29)
//   vertical plane (Sect. 4.4.3): surge, heave, pitch
//     X = (m - X_udot)(1 + w~ q~ m)      / [u~ (m - X_udot + 1 - 2K_u + K_u^2)]        (4.31)
//     Z = (-m + Z_wdot)(1 + u~ q~ X_udot) / [w~ (-m + Z_wdot - 1 + 2K_w - K_w^2)]      (4.32)
//     M = (I_y - M_qdot)(1 + u~ w~ Z_wdot) / [q~ (I_y - M_qdot + 1 - 2K_q + K_q^2)]    (4.33)
//
// Units: the numerators are kg (kg m^2) times a dimensionless bracket, so the printed laws are
// dimensionally inconsistent; read literally in SI they give a force in N (moment in N m) of about
// 1 / (error in m/s or rad/s). That is what is implemented: the laws exactly as printed, in SI.
//
// What the book leaves open, and how it is closed here (docs/control.md):
//  * the desired velocity: an outer kinematic loop, nu_d = J(eta)^-1 (eta_d_dot + Lambda (eta_d - eta))
//    on the plane's earth-frame degrees of freedom only (the others' errors and reference rates set to
//    zero), then nu_d kept in the plane's body degrees of freedom only; nu~ = nu_d - nu.
//  * the singularity at zero error (docs/model.md, erratum 6): divisor e becomes sign(e) max(|e|, epsilon)
//    with sign(0) = 0, so that at exactly zero error the output is zero (the midpoint of the two one-sided
//    limits +-bound; the law is odd in e), and a NaN product gives zero too;
//  * then the output of each degree of freedom is clamped to the largest pure wrench in that degree of
//    freedom alone that the pseudoinverse allocation maps inside the thrusters' command limits
//    (from model.thrust_map = T F_T and vehicle.command_min_V/max_V): the saturation the book's
//    simulation relied on is made explicit, and every output is finite.
// Degrees of freedom outside the plane (roll and pitch in station keeping) get zero output.
// Frames: eta, eta_d in the earth frame (NED), nu, nu~ and the output tau in the body frame.
#pragma once

#include <array>
#include <string>

#include "rovbench/control/controller.h"

namespace rovbench {

/// Which set of the book's laws: the degrees of freedom it controls.
enum class BacksteppingBookPlane {
  StationKeeping,  ///< surge, sway, heave, yaw (x, y, z, psi): Eqs. 4.23, 4.25-4.27
  Horizontal,      ///< surge, sway, yaw (x, y, psi): Eqs. 4.28-4.30
  Vertical,        ///< surge, heave, pitch (x, z, theta): Eqs. 4.31-4.33
};

/// "station-keeping", "horizontal", "vertical".
const char* BacksteppingBookPlaneName(BacksteppingBookPlane plane);

struct BacksteppingBookGains {
  BacksteppingBookPlane plane = BacksteppingBookPlane::StationKeeping;
  /// K_u, K_v, K_w, (K_p unused), K_q, K_r of the virtual controls alpha = K e [-]. The book gives no
  /// values. 0.5: inside (0, 1), so that the virtual state z = (1 - K) e is a genuine, same-signed half of
  /// the error (K = 1 makes z identically zero, K = 0 makes alpha zero: no backstepping step either
  /// way). K only scales the law by M_ii / (M_ii + (1 - K)^2): 0.9974 in surge, 0.9655 in yaw.
  Vec6 k = Vec6::Constant(0.5);
  /// Lambda of the outer loop per earth-frame degree of freedom x, y, z, phi, theta, psi [1/s] (entries
  /// outside the plane unused). 0.1 1/s: the position error decays as exp(-Lambda t) once the inner law
  /// holds nu on nu_d, i.e. 2 % settling in about 39 s, and the 2 m steps of the book's task ask for at
  /// most 0.2 m/s per axis, where drag (about 5 N) is a small fraction of the thrust.
  Vec6 lambda = Vec6::Constant(0.1);
  /// Regularisation of the divisor [m/s, rad/s]: |e| below epsilon counts as epsilon, so that near zero
  /// error the law is a relay of amplitude about 1 / epsilon [N, N m]. Since the force grows as the error
  /// shrinks, every run ends in that relay, chattering at the sample rate. 0.025: the relay (40 N, 39 N m)
  /// in surge, sway, heave and yaw at once, any signs, stays inside the +-100 V limits of the benchmark
  /// vehicle (MinimumUnsaturatedEpsilon() = 0.0185, 35 % margin for the cross-term brackets); with
  /// epsilon = 1e-3 the relay runs at the clamp instead, the thrusters saturate 99.5 % of the time and
  /// the clipped, no longer pure wrench pumps the undamped roll and pitch to 0.19 and 0.34 rad.
  double epsilon = 0.025;
  /// The defaults above (the book gives the laws but no numbers).
  static BacksteppingBookGains Book();
};

class BacksteppingBookController : public Controller {
 public:
  /// InputError for a non-positive or non-finite epsilon, or a negative or non-finite Lambda or K.
  /// Keeps a pointer to `model`, which must outlive the controller.
  BacksteppingBookController(const Model& model, const BacksteppingBookGains& gains);
  BacksteppingBookController(Model&&, const BacksteppingBookGains&) = delete;  // would dangle
  std::string name() const override { return "backstepping-book"; }
  void Reset() override {}
  /// tau = BoundedLaw(DesiredVelocity(x, ref) - nu) [N, N m], zero outside the plane.
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;

  /// The outer loop's body velocity demand nu_d [m/s, rad/s] (zero outside the plane).
  Vec6 DesiredVelocity(const Vec12& x, const Reference& ref) const;
  /// The book's laws for the body velocity error nu~ = nu_d - nu, with the regularised divisor but
  /// not clamped [N, N m]; zero outside the plane and at zero error, zero for a NaN error. Infinite only
  /// where a product of errors overflows a double (|errors| ~ 1e150); BoundedLaw is finite for any input.
  Vec6 Law(const Vec6& nu_error) const;
  /// Law clamped to [lower_bound, upper_bound] per degree of freedom [N, N m].
  Vec6 BoundedLaw(const Vec6& nu_error) const;

  /// The per-degree-of-freedom bounds: the largest pure wrench t e_i (t >= 0 for upper, <= 0 for lower)
  /// whose pseudoinverse allocation T^+ t e_i lies within the command limits; 0 where T^+ e_i = 0
  /// (the degree of freedom is not actuated). For a square invertible T (the benchmark) this is the
  /// exact largest wrench the thrusters can deliver in that degree of freedom alone.
  const Vec6& upper_bound() const { return upper_; }
  const Vec6& lower_bound() const { return lower_; }
  /// Which body (and earth) degrees of freedom the plane controls, in the order of nu (and eta).
  const std::array<bool, 6>& controlled() const { return controlled_; }
  /// The smallest epsilon for which the relay, +-(the law's coefficient M_ii / (M_ii + (1 - K)^2)) /
  /// epsilon in every controlled degree of freedom at once with any signs (the brackets taken as 1),
  /// maps inside every thruster's command limits under T^+ [m/s, rad/s]. +inf if a limit excludes 0.
  double MinimumUnsaturatedEpsilon() const;
  const BacksteppingBookGains& gains() const { return gains_; }

 private:
  const Model* model_;
  BacksteppingBookGains gains_;
  std::array<bool, 6> controlled_{};
  Vec6 upper_ = Vec6::Zero(), lower_ = Vec6::Zero();
  // Inertia terms of the laws: m, X_udot, Y_vdot, Z_wdot, and M(i, i) = rigid + added inertia.
  double m_ = 0.0, x_udot_ = 0.0, y_vdot_ = 0.0, z_wdot_ = 0.0;
  Vec6 m_diag_ = Vec6::Zero();
  MatX pinv_;  // T^+ (n x 6), the harness's default allocation
};

}  // namespace rovbench
