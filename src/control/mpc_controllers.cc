#include "rovbench/control/mpc_controllers.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>

#include "kinematics.h"
#include "rovbench/analysis/frequency.h"
#include "rovbench/analysis/linearize.h"
#include "rovbench/common/errors.h"
#include "rovbench/common/linalg.h"

namespace rovbench {

namespace {

using Clock = std::chrono::steady_clock;

StateSpace Continuous(const MatX& A, const MatX& B) {
  StateSpace ss;
  ss.A = A;
  ss.B = B;
  ss.C = MatX::Identity(A.rows(), A.rows());
  ss.D = MatX::Zero(A.rows(), B.cols());
  for (Eigen::Index i = 0; i < A.rows(); ++i) ss.states.push_back(fmt::format("x{}", i + 1));
  for (Eigen::Index i = 0; i < B.cols(); ++i) ss.inputs.push_back(fmt::format("u{}", i + 1));
  ss.outputs = ss.states;
  return ss;
}

void CheckGains(const MpcGains& g) {
  auto fail = [](const std::string& why) { throw InputError("MPC gains: " + why); };
  if (!std::isfinite(g.sample_time_s) || g.sample_time_s <= 0.0) fail("sample_time_s must be positive");
  if (g.horizon < 1 || g.horizon > 500) fail(fmt::format("horizon must be 1..500, got {}", g.horizon));
  if (g.control_horizon < 1 || g.control_horizon > g.horizon)
    fail(fmt::format("control_horizon must be 1..horizon, got {}", g.control_horizon));
  if (!g.q_pose.allFinite() || !g.q_velocity.allFinite() || (g.q_pose.array() < 0).any() ||
      (g.q_velocity.array() < 0).any())
    fail("state weights must be finite and >= 0");
  if (!std::isfinite(g.r_input) || g.r_input <= 0.0) fail("r_input must be positive");
  if (!std::isfinite(g.s_rate) || g.s_rate < 0.0) fail("s_rate must be >= 0");
  if (!std::isfinite(g.du_max_V) || g.du_max_V < 0.0) fail("du_max_V must be >= 0");
  if (!std::isfinite(g.disturbance_gain) || g.disturbance_gain < 0.0 || g.disturbance_gain > 1.0)
    fail("disturbance_gain must be in [0, 1]");
  if (!std::isfinite(g.design_frequency_rad_s) || g.design_frequency_rad_s <= 0.0)
    fail("design_frequency_rad_s must be positive");
}

// The next command after a failed solve: the last feasible plan shifted by one move (its second
// move), inside the limits; without a plan, the last command.
VecX FallbackCommand(VecX* plan, const VecX& last, int nu, const VecX& lo, const VecX& hi) {
  if (plan->size() >= 2 * nu) {
    const Eigen::Index moves = plan->size() / nu;
    VecX shifted(plan->size());
    for (Eigen::Index k = 0; k < moves; ++k)
      shifted.segment(k * nu, nu) = plan->segment(std::min(k + 1, moves - 1) * nu, nu);
    *plan = shifted;
  }
  const VecX u = plan->size() >= nu ? VecX(plan->head(nu)) : last;
  return u.cwiseMax(lo).cwiseMin(hi);
}

void Record(MpcStats* s, const MpcSolution& sol, double seconds) {
  ++s->solves;
  if (sol.status == "unconstrained") ++s->unconstrained;
  if (!sol.ok) {
    ++s->failures;
    s->last_failure = sol.status;
  }
  s->max_solve_s = std::max(s->max_solve_s, seconds);
}

}  // namespace

std::string MpcDiagnostics(const MpcStats& s, const MpcDesign& d) {
  std::string out = fmt::format("MPC: {} solves ({} unconstrained), {} failures, longest {:.0f} us", s.solves,
                                s.unconstrained, s.failures, s.max_solve_s * 1e6);
  if (s.failures > 0) out += fmt::format(" (last: {}; the fallback command was applied)", s.last_failure);
  out += fmt::format("; terminal cost: DARE residual {:.1e}, RCOND {:.1e}", d.dare_residual, d.dare_rcond);
  return out;
}

std::string MpcController::Diagnostics() const { return MpcDiagnostics(stats_, design_); }
std::string DecentralisedMpcController::Diagnostics() const {
  return MpcDiagnostics(stats_, design_) + fmt::format(" over 6 loops; {} scaling at {:g} rad/s",
                                                       ScalingName(scaling_.method), scaling_.w_rad_s);
}

Vec12 MpcErrorState(const Vec12& x, const Vec6& eta_d) {
  const Vec6 e = -PoseError(eta_d, x.head<6>());  // eta - eta_d, angles wrapped
  const double c = std::cos(x(5)), s = std::sin(x(5));
  Vec12 out;
  out(0) = c * e(0) + s * e(1);  // R_z(psi)' (p - p_d)
  out(1) = -s * e(0) + c * e(1);
  out(2) = e(2);
  out.segment<3>(3) = e.tail<3>();
  out.tail<6>() = x.tail<6>();
  return out;
}

// ------------------------------------------------------------------------------ centralised

MpcController::MpcController(const Model& model, const MpcGains& gains) : model_(&model), gains_(gains) {
  CheckGains(gains);
  const int n = model.vehicle.thruster_count();
  const StateSpace lin = LinearizeFull(model, Vec12::Zero(), VecX::Zero(n));
  MatX Bw = MatX::Zero(12, 6);
  Bw.bottomRows(6) = model.M_inv;  // a body wrench enters as M^-1 tau
  MatX B(12, n + 6);
  B << lin.B, Bw;
  const StateSpace d = DiscretizeZoh(Continuous(lin.A, B), gains.sample_time_s);
  Ad_ = d.A;
  Bd_ = d.B.leftCols(n);
  Bw_ = d.B.rightCols(6);
  Bw_nu_pinv_ = PseudoInverse(Bw_.bottomRows(6));
  Bu_nu_pinv_ = PseudoInverse(Bd_);
  MpcProblem p;
  p.A = Ad_;
  p.B = Bd_;
  Vec12 q;
  q << gains.q_pose, gains.q_velocity;
  p.Q = q.asDiagonal();
  p.R = gains.r_input * MatX::Identity(n, n);
  p.S = gains.s_rate * MatX::Identity(n, n);
  p.horizon = gains.horizon;
  p.control_horizon = gains.control_horizon;
  p.u_min = model.vehicle.command_min_V;
  p.u_max = model.vehicle.command_max_V;
  if (gains.du_max_V > 0.0) p.du_max = VecX::Constant(n, gains.du_max_V);
  mpc_ = std::make_unique<LinearMpc>(p, gains.solver);
  design_.dare_residual = mpc_->terminal_dare().residual;
  design_.dare_rcond = mpc_->terminal_dare().rcond;
  Reset();
}

MpcController::~MpcController() = default;

void MpcController::SetCommandLimits(const VecX& lo, const VecX& hi) {
  const VecX& vlo = model_->vehicle.command_min_V;
  const VecX& vhi = model_->vehicle.command_max_V;
  if (lo.size() != vlo.size() || hi.size() != vhi.size() || (lo.array() < vlo.array()).any() ||
      (hi.array() > vhi.array()).any()) {
    throw InputError(
        "mpc-central: derated limits must have one entry per thruster and lie within the vehicle's");
  }
  mpc_->SetInputBounds(lo, hi);
  lo_ = lo;
  hi_ = hi;
}

void MpcController::Reset() {
  const int n = model_->vehicle.thruster_count();
  u_ = VecX::Zero(n).cwiseMax(model_->vehicle.command_min_V).cwiseMin(model_->vehicle.command_max_V);
  plan_.resize(0);
  lo_ = model_->vehicle.command_min_V;
  hi_ = model_->vehicle.command_max_V;
  mpc_->SetInputBounds(lo_, hi_);
  mpc_->Reset();  // after the bounds: its first warm start lies inside them
  x_prev_.setZero();
  d_.setZero();
  tau_ = model_->thrust_map * u_;
  next_t_ = 0.0;
  started_ = false;
  stats_ = MpcStats{};
}

Vec6 MpcController::Update(double t, double, const Vec12& x, const Reference& ref) {
  if (started_ && t < next_t_ - 1e-9) return tau_;  // zero-order hold between MPC samples
  const int n = model_->vehicle.thruster_count();
  const Vec12 xe = MpcErrorState(x, ref.eta);
  if (started_ && gains_.disturbance_gain > 0.0) {
    const Vec12 predicted = Ad_ * x_prev_ + Bd_ * u_ + Bw_ * d_;
    d_ += gains_.disturbance_gain * Bw_nu_pinv_ * (xe.tail<6>() - predicted.tail<6>());
  }
  started_ = true;
  next_t_ = t + gains_.sample_time_s;
  const VecX& lo = lo_;
  const VecX& hi = hi_;
  // The input that holds zero error against the estimated disturbance: B u_s + B_w d = 0.
  const VecX u_s = (-Bu_nu_pinv_ * (Bw_ * d_)).cwiseMax(lo).cwiseMin(hi);
  VecX x_ref = VecX::Zero(12);
  const control_detail::Attitude att(x.head<6>());
  x_ref.tail(6) = control_detail::BodyRates(att, att.R(), ref.eta_dot);  // follow a moving reference
  const auto t0 = Clock::now();
  const MpcSolution sol = mpc_->Solve(xe, u_, x_ref, u_s, Bw_ * d_);
  Record(&stats_, sol, std::chrono::duration<double>(Clock::now() - t0).count());
  if (sol.ok) {
    plan_ = sol.moves;
    u_ = sol.moves.head(n);
  } else {
    u_ = FallbackCommand(&plan_, u_, n, lo, hi);
  }
  x_prev_ = xe;
  tau_ = model_->thrust_map * u_;
  return tau_;
}

// ------------------------------------------------------------------------------ decentralised

struct DecentralisedMpcController::Loop {
  int dof = 0, thruster = 0;
  double post = 1.0;
  MatX Ad, Bd, Bw;  // 2 x 2, 2 x 1, 2 x 1
  std::unique_ptr<LinearMpc> mpc;
  VecX v = VecX::Zero(1), plan;
  Eigen::Vector2d x_prev = Eigen::Vector2d::Zero();
  double d = 0.0;  // disturbance wrench on this degree of freedom [N, N m]
  VecX lo, hi;     // bounds on v
};

DecentralisedMpcController::DecentralisedMpcController(const Model& model, const MpcGains& gains)
    : model_(&model), gains_(gains) {
  CheckGains(gains);
  const int n = model.vehicle.thruster_count();
  if (n != 6) {
    throw InputError(
        fmt::format("mpc (decentralised): pairs each of the 6 degrees of freedom with one thruster, "
                    "so it needs 6 thrusters; this vehicle has {} (use mpc-central)",
                    n));
  }
  const StateSpace lin = LinearizeFull(model, Vec12::Zero(), VecX::Zero(n));
  const MatX Avv = lin.A.bottomRightCorner(6, 6), Bv = lin.B.bottomRows(6);
  // The plant the loops see: from the thruster commands themselves (the book's G, Sect. 4.6.1), or
  // from a body wrench through the pseudoinverse allocation u = T^+ tau.
  const MatX Tpinv = PseudoInverse(model.thrust_map);
  const MatX input_map =
      gains.decentralised_input == MpcDecentralisedInput::Thrusters ? MatX::Identity(n, n) : Tpinv;
  const MatX Bplant = Bv * input_map;  // d nu_dot / d (plant input)
  const double w0 = gains.design_frequency_rad_s;
  const MatXc G = (std::complex<double>(0.0, w0) * MatXc::Identity(6, 6) - Avv.cast<std::complex<double>>())
                      .partialPivLu()
                      .solve(Bplant.cast<std::complex<double>>());
  scaling_ = DesignScaling(G, w0, gains.scaling);
  // Loop i drives plant input pairing[i] with gain post_i: its thruster commands are k_i v_i.
  MatX K = MatX::Zero(n, 6);
  for (int i = 0; i < 6; ++i) {
    const int j = scaling_.pairing[static_cast<std::size_t>(i)];
    K.col(i) = scaling_.post(i) * input_map.col(j);
  }
  // Bounds on each v_i such that every combination stays within the command limits: the largest
  // box inscribed in {v : lo <= K v <= hi} with the shape of the single-loop maxima. With thruster
  // pairing K is a scaled permutation and this is exact.
  VecX beta(6);
  const VecX& lo_u = model.vehicle.command_min_V;
  const VecX& hi_u = model.vehicle.command_max_V;
  const VecX room = hi_u.cwiseMin(-lo_u);  // symmetric room around zero [V]
  for (int i = 0; i < 6; ++i) beta(i) = (room.array() / K.col(i).cwiseAbs().array().max(1e-300)).minCoeff();
  double c = 1.0;
  for (int j = 0; j < n; ++j) {
    const double used = K.row(j).cwiseAbs().dot(beta.transpose());
    if (used > room(j)) c = std::min(c, room(j) / used);
  }
  beta *= c;
  K_ = K;
  for (int i = 0; i < 6; ++i) {
    auto loop = std::make_unique<Loop>();
    loop->dof = i;
    loop->thruster = scaling_.pairing[static_cast<std::size_t>(i)];
    loop->post = scaling_.post(i);
    const double b = (Bv * K.col(i))(i);
    MatX A(2, 2), B(2, 2);
    A << 0.0, lin.A(i, 6 + i), lin.A(6 + i, i), Avv(i, i);
    B << 0.0, 0.0, b, model.M_inv(i, i);
    const StateSpace d = DiscretizeZoh(Continuous(A, B), gains.sample_time_s);
    loop->Ad = d.A;
    loop->Bd = d.B.leftCols(1);
    loop->Bw = d.B.rightCols(1);
    if (std::abs(b) < 1e-12) {
      throw InputError(fmt::format("mpc (decentralised): input {} paired with {} has no direct effect on it",
                                   loop->thruster + 1, kStateNames[6 + i]));
    }
    // The input weight refers to the thruster commands the loop causes: r |k_i|^2 v^2.
    const double k2 = K.col(i).squaredNorm();
    loop->lo = VecX::Constant(1, -beta(i));
    loop->hi = VecX::Constant(1, beta(i));
    MpcProblem p;
    p.A = loop->Ad;
    p.B = loop->Bd;
    p.Q = Eigen::Vector2d(gains.q_pose(i), gains.q_velocity(i)).asDiagonal();
    // The weights refer to the physical command u = post v: r u^2 = r post^2 v^2.
    p.R = MatX::Constant(1, 1, gains.r_input * k2);
    p.S = MatX::Constant(1, 1, gains.s_rate * k2);
    p.horizon = gains.horizon;
    p.control_horizon = gains.control_horizon;
    p.u_min = loop->lo;
    p.u_max = loop->hi;
    if (gains.du_max_V > 0.0) p.du_max = VecX::Constant(1, gains.du_max_V / K.col(i).cwiseAbs().maxCoeff());
    loop->mpc = std::make_unique<LinearMpc>(p, gains.solver);
    design_.dare_residual = std::max(design_.dare_residual, loop->mpc->terminal_dare().residual);
    design_.dare_rcond = i == 0 ? loop->mpc->terminal_dare().rcond
                                : std::min(design_.dare_rcond, loop->mpc->terminal_dare().rcond);
    loops_.push_back(std::move(loop));
  }
  Reset();
}

DecentralisedMpcController::~DecentralisedMpcController() = default;

void DecentralisedMpcController::Reset() {
  u_ = VecX::Zero(6).cwiseMax(model_->vehicle.command_min_V).cwiseMin(model_->vehicle.command_max_V);
  for (auto& l : loops_) {
    l->v = VecX::Zero(1);
    l->plan.resize(0);
    l->d = 0.0;
    l->x_prev.setZero();
    l->mpc->Reset();  // its bounds never change, so a reset warm start is the constructor's
  }
  tau_ = model_->thrust_map * u_;
  next_t_ = 0.0;
  started_ = false;
  stats_ = MpcStats{};
}

Vec6 DecentralisedMpcController::Update(double t, double, const Vec12& x, const Reference& ref) {
  if (started_ && t < next_t_ - 1e-9) return tau_;
  const Vec12 xe = MpcErrorState(x, ref.eta);
  const control_detail::Attitude att(x.head<6>());
  const Vec6 nu_ref = control_detail::BodyRates(att, att.R(), ref.eta_dot);
  for (auto& l : loops_) {
    const int i = l->dof;
    const Eigen::Vector2d xi(xe(i), xe(6 + i));
    if (started_ && gains_.disturbance_gain > 0.0) {
      // Everything the loop's own model does not explain (the other loops' thrusters, the current,
      // the neglected coupling) is lumped into one wrench on its degree of freedom.
      const Eigen::Vector2d predicted = l->Ad * l->x_prev + l->Bd * l->v(0) + l->Bw * l->d;
      l->d += gains_.disturbance_gain * (xi(1) - predicted(1)) / l->Bw(1, 0);
    }
    const double v_s = std::clamp(-(l->Bw(1, 0) * l->d) / l->Bd(1, 0), l->lo(0), l->hi(0));
    const VecX a = l->Bw * l->d;
    const auto t0 = Clock::now();
    const MpcSolution sol =
        l->mpc->Solve(xi, l->v, Eigen::Vector2d(0.0, nu_ref(i)), VecX::Constant(1, v_s), a);
    Record(&stats_, sol, std::chrono::duration<double>(Clock::now() - t0).count());
    if (sol.ok) {
      l->plan = sol.moves;
      l->v = sol.moves.head(1);
    } else {
      l->v = FallbackCommand(&l->plan, l->v, 1, l->lo, l->hi);
    }
    l->x_prev = xi;
  }
  VecX v(6);
  for (const auto& l : loops_) v(l->dof) = l->v(0);
  // Undo the scaling (and apply the allocation): u = K v with K = input_map P diag(post). Within the
  // inscribed bounds this is inside the limits; the clip only removes rounding.
  u_ = (K_ * v).cwiseMax(model_->vehicle.command_min_V).cwiseMin(model_->vehicle.command_max_V);
  started_ = true;
  next_t_ = t + gains_.sample_time_s;
  tau_ = model_->thrust_map * u_;
  return tau_;
}

}  // namespace rovbench
