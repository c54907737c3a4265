// Model predictive controllers of the benchmark ROV (book Sect. 4.6; the text stops after the
// scaling step, so the rest is designed with standard methods: docs/control.md, "MPC").
//
// Both run at their own sample time (default 0.1 s, 10 Hz) inside the 100 Hz harness and hold their
// wrench in between. Both predict with the exact linearisation of the nonlinear model at rest
// (LinearizeFull at x = 0, u = 0), discretised by zero-order hold, in error coordinates
//   x = [R_z(psi)' (p - p_d); phi - phi_d; theta - theta_d; psi - psi_d; nu]   (12)
// (the position error turned into the heading frame, so that the model linearised at psi = 0 holds
// at any heading). Offset-free tracking: a constant body-wrench disturbance d is estimated from the
// velocity prediction error, d <- d + kappa B_d^+ (nu - nu_predicted), and the steady-state input
// that cancels it becomes the input reference (Muske & Badgwell 2002; Pannocchia & Rawlings 2003).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rovbench/analysis/interaction.h"
#include "rovbench/control/controller.h"
#include "rovbench/control/mpc.h"

namespace rovbench {

/// What the decentralised loops drive: a body wrench through the pseudoinverse allocation (default),
/// or the thruster commands themselves, paired one to one (the book's plant; it loses the benchmark
/// vehicle: docs/control.md).
enum class MpcDecentralisedInput { Wrench, Thrusters };

struct MpcGains {
  double sample_time_s = 0.1;  ///< MPC period [s]; a multiple of the harness period is best
  int horizon = 20;            ///< N prediction steps (2 s at 10 Hz), with the DARE terminal cost
  int control_horizon = 5;     ///< Nc moves, held constant after
  /// State weights: pose error [1/m^2, 1/rad^2] and velocity [s^2/m^2, s^2/rad^2]. Bryson's rule,
  /// 1 / (acceptable value)^2, with 0.5 m and 0.5 rad of yaw, 0.1 rad of roll and pitch, 0.32 m/s
  /// (rad/s): from a sweep on the book's task, the fastest set keeping pitch under 0.1 rad for the
  /// centralised MPC (which otherwise pitches to 0.19 rad using the surge-pitch coupling).
  Vec6 q_pose = (Vec6() << 4, 4, 4, 100, 100, 4).finished();
  Vec6 q_velocity = Vec6::Constant(10.0);
  double r_input = 1e-4;          ///< weight on each thruster command [1/V^2] (1 / (100 V)^2)
  double s_rate = 0.0;            ///< weight on each command's change per step [1/V^2]
  double du_max_V = 0.0;          ///< rate limit per MPC step [V]; 0: none
  double disturbance_gain = 0.3;  ///< kappa in (0, 1] of the disturbance estimate; 0: no offset-free action
  MpcSolver solver = MpcSolver::Auto;
  // Decentralised only (book Sect. 4.6.1):
  ScalingMethod scaling = ScalingMethod::Edmunds;
  double design_frequency_rad_s = 0.38;
  MpcDecentralisedInput decentralised_input = MpcDecentralisedInput::Wrench;
};

/// Solver bookkeeping, reported by `rovbench control`: every failure is counted, never silent.
struct MpcStats {
  long solves = 0, unconstrained = 0, failures = 0;  ///< failures: fallback commands applied
  std::string last_failure;                          ///< status of the last failed solve
  double max_solve_s = 0.0;                          ///< longest solve (wall clock)
};

/// The terminal cost's design, reported beside the statistics: the accuracy figures of the DARE
/// solution behind it (DareSolution); for the decentralised scheme the worst over its six loops (the
/// largest residual, the smallest RCOND). Fixed at construction; Reset does not touch it.
struct MpcDesign {
  double dare_residual = 0.0;  ///< relative residual of the Riccati equation at P (~1e-15 when sound)
  double dare_rcond = 0.0;     ///< SLICOT SB02OD's reciprocal condition estimate, in (0, 1]
};

/// One MPC on the whole 12-state model, inputs the n thruster commands [V] (box constraints exactly
/// the command limits; optional rate limits). A failed solve applies the last feasible plan shifted
/// by one step, clipped to the limits (or the last command if there is none).
class MpcController : public Controller {
 public:
  MpcController(const Model& model, const MpcGains& gains);
  MpcController(Model&&, const MpcGains&) = delete;
  ~MpcController() override;
  std::string name() const override { return "mpc-central"; }
  void Reset() override;
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  std::string Diagnostics() const override;

  const MpcStats& stats() const { return stats_; }
  const MpcDesign& design() const { return design_; }
  /// Derates the thrusters from the next MPC sample on (limits inside the vehicle's) [V]. With a
  /// rate limit, a command that cannot reach the new box in one step is infeasible: the fallback
  /// (the last plan shifted, clipped to the new box) applies and is counted.
  void SetCommandLimits(const VecX& lo, const VecX& hi);
  const VecX& last_command() const { return u_; }          ///< n thruster commands [V]
  const Vec6& disturbance_estimate() const { return d_; }  ///< body wrench [N, N m]
  LinearMpc& mpc() { return *mpc_; }

 private:
  const Model* model_;
  MpcGains gains_;
  std::unique_ptr<LinearMpc> mpc_;
  MatX Ad_, Bd_, Bw_;  // discrete model, its thruster input and its wrench input
  MatX Bw_nu_pinv_;    // (B_w velocity rows)^+
  MatX Bu_nu_pinv_;    // (B_u velocity rows)^+
  VecX u_, plan_;      // applied command, last feasible plan
  VecX lo_, hi_;       // command limits in force [V]
  Vec12 x_prev_ = Vec12::Zero();
  Vec6 d_ = Vec6::Zero();
  Vec6 tau_ = Vec6::Zero();
  double next_t_ = 0.0;
  bool started_ = false;
  MpcStats stats_;
  MpcDesign design_;
};

/// The book's decentralised scheme: the velocity plant G(s) = (sI - A_vv)^-1 B_v T^+ (body wrench,
/// through the pseudoinverse allocation, to body velocities; or the thruster commands themselves) is
/// scaled at the design frequency with diagonal pre- and post-compensators and a pairing
/// (DesignScaling), G_s = diag(pre) G P diag(post); each loop i then has its own MPC on the
/// two-state subsystem (pose error i, velocity i) driven by its scaled input v_i, with its own
/// disturbance estimate absorbing the interaction from the other loops; the commands are unscaled
/// and allocated, u = T^+ P diag(post) v. Each v_i is bounded by the largest box inscribed in the
/// command limits, so no combination of loops commands outside them. Needs 6 thrusters (a square
/// pairing): InputError otherwise.
class DecentralisedMpcController : public Controller {
 public:
  DecentralisedMpcController(const Model& model, const MpcGains& gains);
  DecentralisedMpcController(Model&&, const MpcGains&) = delete;
  ~DecentralisedMpcController() override;
  std::string name() const override { return "mpc"; }
  void Reset() override;
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  std::string Diagnostics() const override;

  const MpcStats& stats() const { return stats_; }
  const MpcDesign& design() const { return design_; }
  const Scaling& scaling() const { return scaling_; }
  const VecX& last_command() const { return u_; }

 private:
  struct Loop;
  const Model* model_;
  MpcGains gains_;
  Scaling scaling_;
  std::vector<std::unique_ptr<Loop>> loops_;
  MatX K_;  // n x 6: thruster commands per unit of each loop's scaled input
  VecX u_;
  Vec6 tau_ = Vec6::Zero();
  double next_t_ = 0.0;
  bool started_ = false;
  MpcStats stats_;
  MpcDesign design_;
};

/// "MPC: 3001 solves (2950 unconstrained), 0 failures, longest 85 us; terminal cost: DARE residual
/// 2.6e-15, RCOND 7.4e-02" (+ the last failure before the "; terminal cost").
std::string MpcDiagnostics(const MpcStats& s, const MpcDesign& d);

/// The MPC error coordinates above for state x and reference eta_d (12).
Vec12 MpcErrorState(const Vec12& x, const Vec6& eta_d);

}  // namespace rovbench
