// An extended Kalman filter for the 12-state ROV, x = [eta; nu]:
//   eta = [x y z phi theta psi]  NED position [m] and Euler angles zyx [rad]
//   nu  = [u v w p q r]          body linear [m/s] and angular [rad/s] velocity
// (rovbench/model/types.h): the extended Kalman filter of Fossen 2011 Sect. 11.3 (Kalman filter
// design for marine craft) with the vehicle's own nonlinear model as the process model, in the
// hybrid form of Simon 2006 Sect. 13.2 (continuous model, discrete measurements).
//
// Process model (continuous, Eq. 1.45 of the book = Fossen 2011 Eqs. 7.1, 10.1):
//   x_dot = f(x, tau + w) = StateDerivative(model, x, tau + w, current),
//   w ~ zero-order-hold white generalized force [N, N m], body frame, entering as nu_dot += M^-1 w.
// Over each control period dt, w is constant with covariance Qc / dt (Qc = diag(intensity), the
// continuous-time power spectral density [N^2 s, N^2 m^2 s]): as dt -> 0 this is white noise of
// intensity Qc, and it is exactly what a simulator can inject (Bar-Shalom 2001 Sects. 6.2-6.3: the
// discretized continuous-time and the piecewise-constant white noise models).
//
// Discrete prediction over dt (Simon 2006 Sect. 13.2; Van Loan's integral for Qd, here by series):
//   x^-   = RK4 of f(x, tau) over dt (prediction_substeps equal steps),
//   A     = df/dx at x^+ (12x12, central differences or Eigen AutoDiff),
//   F     = expm(A dt) ~ I + A dt + (A dt)^2/2 + (A dt)^3/6,
//   Gamma = int_0^dt expm(A s) ds [0; M^-1] ~ dt (I + A dt/2 + (A dt)^2/6 + (A dt)^3/24) [0; M^-1],
//   P^-   = F P^+ F' + Gamma (Qc / dt) Gamma'.
// The truncation error of the series is below (|A| dt)^4 / 24: at 100 Hz the fastest mode of the
// benchmark (the undamped roll restoring oscillation, 7.42 rad/s) gives 1.3e-6.
//
// Measurement updates (Fossen 2011 Sect. 11.3; Simon 2006 Sect. 5.1 for the Joseph form):
// each instrument present in a Measurements reading is a linear measurement y = H x + v with H a
// selection of state rows and R = diag(max(noise_std, measurement_std_floor)^2); updates are
// sequential in instrument order (dvl, gyro, attitude, depth, position_fix), which is exact since
// the instruments' noises are independent. Angle innovations are wrapped into (-pi, pi]; the
// estimate's psi itself is not wrapped, so it stays continuous like the plant's.
//   K = P H' (H P H' + R)^-1,  x += K (y - H x),  P = (I - K H) P (I - K H)' + K R K',  P = (P + P')/2.
//
// Observability: x and y are measured only by the position fix. Without it they are dead-reckoned
// (integrated DVL velocity and heading) and their covariance grows without bound; z (depth),
// attitude and nu stay bounded. Sensor biases are not estimated: a bias appears as estimation error.
//
// Nothing here allocates per step with the default JacobianMethod::kCentralDifference.
#pragma once

#include <array>
#include <string>

#include "rovbench/model/dynamics.h"
#include "rovbench/model/types.h"
#include "rovbench/navigation/sensors.h"

namespace rovbench {

using Mat12 = Eigen::Matrix<double, 12, 12>;

/// How A = df/dx is formed.
enum class JacobianMethod {
  /// (f(x + h e_j) - f(x - h e_j)) / 2h with h = eps^(1/3) max(1, |x_j|): 24 evaluations of the
  /// double model, no allocation, error ~eps^(2/3) ~ 4e-11 relative (truncation h^2 f''' / 6 and
  /// rounding eps |f| / h balance at this h), far below what the covariance propagation resolves.
  kCentralDifference,
  /// Exact, through the Eigen::AutoDiffScalar<VectorXd> instantiation of StateDerivative; allocates
  /// a derivative vector per operation (about 3x the time of kCentralDifference).
  kAutoDiff,
};

/// Tuning of the filter. The defaults are documented in docs/navigation.md.
struct NavigationFilterOptions {
  /// P0 = diag(initial_std^2): x y z [m], phi theta psi [rad], u v w [m/s], p q r [rad/s].
  Vec12 initial_std = (Vec12() << 1.0, 1.0, 1.0, 0.2, 0.2, 0.2, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05).finished();
  /// Qc: power spectral density of the generalized-force noise w per DOF, surge sway heave
  /// [N^2 s] and roll pitch yaw [N^2 m^2 s]; a 1 N (0.1 N m) disturbance correlated over ~1 s.
  Vec6 force_noise_intensity = (Vec6() << 1.0, 1.0, 1.0, 0.01, 0.01, 0.01).finished();
  /// The current the process model assumes, constant in NED [m/s] (StateDerivative's current_ned).
  Vec3 current_ned = Vec3::Zero();
  /// RK4 steps per Predict for the state (the covariance is propagated once per Predict).
  int prediction_substeps = 1;
  /// Lower limit on each instrument's noise std in R (in the instrument's unit): a noise-free
  /// instrument is trusted as if it had this much noise, so H P H' + R stays invertible and P
  /// positive definite.
  double measurement_std_floor = 1e-4;
  JacobianMethod jacobian = JacobianMethod::kCentralDifference;
};

/// Throws InputError naming the key below `source` (e.g. "navigation.filter.initial_std[3]: must
/// be positive and finite, got 0 [rad]"): initial_std not positive finite, force_noise_intensity
/// negative or not finite, current_ned not finite, prediction_substeps outside [1, 1000],
/// measurement_std_floor not positive finite.
void ValidateNavigationFilterOptions(const NavigationFilterOptions& options, const std::string& source);

/// A = df/dx (12x12) of StateDerivative(model, x, tau, current_ned) at (x, tau).
Mat12 StateJacobian(const Model& model, const Vec12& x, const Vec6& tau, const Vec3& current_ned,
                    JacobianMethod method);

/// truth - estimate (12) with the three Euler-angle errors wrapped into (-pi, pi].
Vec12 NavigationError(const Vec12& truth, const Vec12& estimate);

class NavigationFilter {
 public:
  /// Copies the model; takes R from `sensors` (noise_std of every instrument, enabled or not:
  /// `enabled` is the sampler's business, the filter uses whatever reading is present). Throws
  /// InputError (naming `source`) on bad options or a negative / non-finite noise_std. The state
  /// starts at rest at the origin with P0; call Reset.
  NavigationFilter(const Model& model, const NavigationFilterOptions& options,
                   const NavigationSensors& sensors, const std::string& source = "navigation.filter");

  /// x = x0_estimate, P = P0 of the options, time 0.
  void Reset(const Vec12& x0_estimate);
  /// x = x0_estimate, P = P0 (12x12 symmetric positive definite), time 0.
  void Reset(const Vec12& x0_estimate, const Mat12& P0);

  /// Propagates x and P over dt [s] (> 0) with the body-frame wrench tau_body [N, N m] held
  /// constant (what the thrusters apply over the control period, as the loop knows it). Throws
  /// RunError when the estimate comes within kEulerMarginRad of theta = +-90 deg, or the state or
  /// covariance becomes non-finite, naming the time.
  void Predict(double dt, const Vec6& tau_body);

  /// Sequential updates with every reading present in `m`. Throws RunError on a non-finite
  /// reading, state or covariance, naming the instrument and the time.
  void Update(const Measurements& m);

  const Vec12& state() const { return x_; }
  const Mat12& covariance() const { return P_; }
  /// Time since Reset: the sum of the dt of each Predict [s].
  double time_s() const { return t_; }

  /// Normalized estimation error squared e' P^-1 e, e = NavigationError(truth, state()) (Bar-Shalom
  /// 2001 Sect. 5.4): chi-square with 12 degrees of freedom for a consistent filter. Throws RunError
  /// when P is not positive definite.
  double Nees(const Vec12& truth) const;

 private:
  /// One linear update with the M components of instrument `which` (y padded to 3).
  template <int M>
  void UpdateBlock(NavigationInstrument which, const Vec3& y);
  void CheckFinite(const char* stage) const;
  void CheckEulerMargin() const;

  Model model_;
  NavigationFilterOptions options_;
  std::string source_;
  Mat12 P0_;
  std::array<Vec3, kNavigationInstrumentCount> r_var_{};  ///< R diagonal per instrument (padded)
  Vec6 qc_ = Vec6::Zero();                                ///< Qc diagonal [N^2 s, N^2 m^2 s]
  Vec12 x_ = Vec12::Zero();
  Mat12 P_;
  double t_ = 0.0;
};

}  // namespace rovbench
