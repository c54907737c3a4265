// The book's controllers (Sects. 4.2-4.4) and a standard vectorial backstepping controller.
#pragma once

#include <memory>
#include <string>

#include "rovbench/control/controller.h"

namespace rovbench {

/// PD with gravity compensation (Eq. 4.4 as corrected in docs/model.md, erratum 4):
///   tau = J(eta)^T Kp e - J(eta)^T Kd J(eta) nu + g(eta),  e = eta_d - eta.
/// Lyapunov function V = 0.5 (nu' M nu + e' Kp e) (Eq. 4.5), non-increasing for a constant
/// set-point (Eq. 4.8). Book gains: Kp = 1.2, Kd = 0.75 on every degree of freedom.
struct PdGravityGains {
  Vec6 kp = Vec6::Constant(1.2);   ///< [N/m, N m/rad]
  Vec6 kd = Vec6::Constant(0.75);  ///< [N s/m, N m s/rad]
};
class PdGravityController : public Controller {
 public:
  PdGravityController(const Model& model, const PdGravityGains& gains);
  PdGravityController(Model&&, const PdGravityGains&) = delete;  // keeps a pointer to the model
  std::string name() const override { return "pd-gravity"; }
  void Reset() override {}
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  /// V of Eq. 4.5 for a set-point eta_d [J].
  double Lyapunov(const Vec12& x, const Vec6& eta_d) const;
  const Model& model() const { return *model_; }
  const PdGravityGains& gains() const { return gains_; }

 private:
  const Model* model_;
  PdGravityGains gains_;
};

/// PID-P cascade (Sect. 4.2, Fig. 4.3). Outer loop, per earth-frame degree of freedom: a PID on the
/// pose error with derivative on measurement gives an earth-frame velocity demand
///   eta_dot_c = eta_d_dot + Kp e + Ki int(e) - Kd (eta_dot - eta_d_dot) ;
/// the kinematics join the loops: nu_c = J(eta)^-1 eta_dot_c. Inner loop, per body degree of freedom:
///   tau = Kv (nu_c - nu)   (no model terms: the book's inner loop is a plain P).
/// Anti-windup: the integrator stops (conditional integration) while the limits leave a wrench
/// unmet; along a direction a thruster fault made unreachable it only stops growing
/// (ProjectOutWindup); and the integral term's contribution |Ki int(e)| is clamped to integral_limit.
struct PidPGains {
  Vec6 outer_kp, outer_ki, outer_kd;  ///< [1/s, 1/s^2, -]
  Vec6 inner_kp;                      ///< [N s/m, N m s/rad]
  double integral_limit = 0.5;        ///< bound on |Ki int(e)| per degree of freedom [m/s, rad/s]
  /// The book's gains (Sect. 4.2; unstable on the book's own model, docs/model.md, erratum 10).
  static PidPGains Book();
  /// The default tuned set (docs/control.md gives the rule).
  static PidPGains Tuned(const Model& model);
};
class PidPController : public Controller {
 public:
  PidPController(const Model& model, const PidPGains& gains);
  PidPController(Model&&, const PidPGains&) = delete;  // keeps a pointer to the model
  std::string name() const override { return "pid-p"; }
  void Reset() override;
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  void OnSaturation(const Vec6& unmet) override;
  void OnAllocation(const AllocationResult& a) override;
  const Model& model() const { return *model_; }
  const PidPGains& gains() const { return gains_; }

 private:
  const Model* model_;
  PidPGains gains_;
  Vec6 integral_ = Vec6::Zero();
  bool hold_integral_ = false;
  Vec6 unreachable_ = Vec6::Zero();
};

/// Vectorial integrator backstepping (Fossen 2011 Ch. 13; docs/model.md, erratum 6):
///   z1 = eta - eta_d, alpha = J^-1 (eta_d_dot - K1 z1), z2 = nu - alpha,
///   tau = M alpha_dot + C(nu) alpha + D(nu) alpha + g(eta) - J^T z1 - K2 z2,
/// with alpha_dot computed exactly (d/dt J^-1 by automatic differentiation along eta_dot).
/// V = 0.5 z1'z1 + 0.5 z2' M z2 has V_dot = -z1'K1 z1 - z2'(D + K2) z2 <= 0 in continuous time.
struct BacksteppingGains {
  Vec6 k1 = Vec6::Constant(0.1);   ///< [1/s]
  Vec6 k2 = Vec6::Constant(20.0);  ///< [N s/m, N m s/rad]
};
class BacksteppingController : public Controller {
 public:
  BacksteppingController(const Model& model, const BacksteppingGains& gains);
  BacksteppingController(Model&&, const BacksteppingGains&) = delete;  // keeps a pointer to the model
  std::string name() const override { return "backstepping"; }
  void Reset() override {}
  Vec6 Update(double t, double dt, const Vec12& x, const Reference& ref) override;
  /// V = 0.5 z1'z1 + 0.5 z2' M z2 for the reference [J-like units].
  double Lyapunov(const Vec12& x, const Reference& ref) const;
  const Model& model() const { return *model_; }
  const BacksteppingGains& gains() const { return gains_; }

 private:
  Vec6 Alpha(const Vec12& x, const Reference& ref) const;
  const Model* model_;
  BacksteppingGains gains_;
};

}  // namespace rovbench
