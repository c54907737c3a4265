#include "rovbench/control/allocation.h"

#include <dlib/matrix.h>
#include <dlib/optimization/optimization_solve_qp_using_smo.h>
#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rovbench/common/errors.h"
#include "rovbench/common/linalg.h"

namespace rovbench {

namespace {

// SNAME names of the wrench components, for error messages a user can act on.
constexpr const char* kWrenchNames[6] = {"X", "Y", "Z", "K", "M", "N"};

// Regularisation of the Constrained QP relative to the mean eigenvalue of A'A: large enough to make
// the QP strictly convex and to pick the minimum-norm split among redundant thrusters, small enough
// that it moves the wrench residual by far less than the limits do (1e-9 of the typical curvature).
constexpr double kRegularisation = 1e-9;
// dlib's stopping rule: the projected gradient step is below this fraction of the typical |u|.
constexpr double kQpTolerance = 1e-10;
// dlib's iteration budget: first chunk, growth factor, total (dlib's default). The active set is
// usually certified after the first one or two chunks (a few microseconds); the total bounds a
// problem that never certifies to a few milliseconds, after which the clipped command stands.
constexpr unsigned long kQpFirstChunk = 16;
constexpr unsigned long kQpChunkGrowth = 4;
constexpr unsigned long kQpMaxIterations = 30000;
// A command this close to a limit [V] counts as saturated: the QP returns limits exactly, and the
// inverse methods clip exactly, so only genuine saturation lands here.
constexpr double kSaturationTolerance = 1e-12;
// The polish accepts a free command this far outside its limit (relative to the limit's size) as
// rounding and clips it; a genuinely infeasible active set overshoots by far more.
constexpr double kFeasibilitySlack = 1e-10;
// Relative tolerance on the KKT multiplier signs, against |A| |tau|: rounding of the gradient is
// ~1e-15 of that, a wrong active set gives multipliers of the order of the residual itself.
constexpr double kMultiplierTolerance = 1e-10;
// A QP iterate this close to a limit (relative to the command range) is taken as saturated there
// by the polish; its least-squares solve and KKT check then confirm or reject that guess.
constexpr double kActiveSetTolerance = 1e-9;

VecX CheckedWeights(const VecX& weights, int n) {
  if (weights.size() == 0) return VecX::Ones(n);
  if (weights.size() != n) {
    throw InputError(
        fmt::format("allocation weights: needs {} entries (one per thruster), got {}", n, weights.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(weights(i)) || weights(i) <= 0.0) {
      throw InputError(fmt::format("allocation weights: thruster {} needs a positive finite weight, got {}",
                                   i + 1, weights(i)));
    }
  }
  return weights;
}

enum class Bound { kFree, kLower, kUpper };

// Exact minimum-norm least squares on the free commands with the others held at their limits:
// u_F = A_F^+ (tau - A_S u_S). Returns false if the result leaves the limits beyond rounding (which
// is clipped); then the active set was wrong.
bool SolveOnFreeSet(const Mat6X& a, const Vec6& tau, const VecX& lo, const VecX& hi,
                    const std::vector<Bound>& active, VecX* u) {
  const Eigen::Index n = a.cols();
  std::vector<Eigen::Index> free;
  Vec6 rhs = tau;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (active[i] == Bound::kFree) {
      free.push_back(i);
    } else {
      (*u)(i) = active[i] == Bound::kLower ? lo(i) : hi(i);
      rhs -= a.col(i) * (*u)(i);
    }
  }
  const auto m = static_cast<Eigen::Index>(free.size());
  if (m == 0) return true;
  MatX a_free(6, m);
  for (Eigen::Index k = 0; k < m; ++k) a_free.col(k) = a.col(free[k]);
  const VecX u_free = PseudoInverse(a_free) * rhs;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index i = free[k];
    const double slack = kFeasibilitySlack * std::max({1.0, std::abs(lo(i)), std::abs(hi(i))});
    if (!(u_free(k) >= lo(i) - slack && u_free(k) <= hi(i) + slack)) return false;
    (*u)(i) = std::clamp(u_free(k), lo(i), hi(i));
  }
  return true;
}

// Whether u satisfies the KKT conditions of the unregularised problem on the given active set:
// with g the gradient of 0.5 ||A u - tau||^2, commands held at an upper limit need g <= tol
// (lowering them would not help), at a lower limit g >= -tol. Free ones have g = 0 by construction.
bool MultipliersValid(const Mat6X& a, const Vec6& tau, const std::vector<Bound>& active, const VecX& u,
                      double tol, VecX* g) {
  *g = a.transpose() * (a * u - tau);
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (active[i] == Bound::kUpper && (*g)(i) > tol) return false;
    if (active[i] == Bound::kLower && (*g)(i) < -tol) return false;
  }
  return true;
}

// Active-set polish of the QP iterate. The regularisation keeps the QP strictly convex but makes it
// ill-conditioned wherever thrusters are redundant: along their null space the curvature is only
// ~reg, so each projected-gradient step removes ~1e-9 of the error there. dlib then finds the
// saturated set quickly but not the split among redundant free thrusters, and may stop at max_iter.
// Given that set, the exact optimum of the unregularised problem is one least-squares solve; it is
// accepted only if it is feasible and the KKT multiplier signs hold. Saturated commands with a zero
// multiplier (a redundant partner can take up the slack) are then released once, so that the
// minimum-norm split wins as the regularisation intends. Returns false, leaving `*u` alone, if the
// active set does not certify.
bool Polish(const Mat6X& a, const Vec6& tau, const VecX& lo, const VecX& hi, VecX* u) {
  const Eigen::Index n = a.cols();
  const double tol = kMultiplierTolerance * a.norm() * std::max(tau.norm(), (a * *u).norm());
  // dlib's Nesterov step averages two clamped points, which can leave a saturated command an ulp
  // inside its limit; anything this close is taken as held there.
  std::vector<Bound> active(static_cast<std::size_t>(n), Bound::kFree);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double near = kActiveSetTolerance * std::max(1.0, hi(i) - lo(i));
    if ((*u)(i) <= lo(i) + near) {
      active[i] = Bound::kLower;
    } else if ((*u)(i) >= hi(i) - near) {
      active[i] = Bound::kUpper;
    }
  }

  VecX polished = *u, g;
  if (!SolveOnFreeSet(a, tau, lo, hi, active, &polished) ||
      !MultipliersValid(a, tau, active, polished, tol, &g)) {
    return false;
  }
  std::vector<Bound> released = active;
  bool any_released = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (active[i] != Bound::kFree && std::abs(g(i)) <= tol) {
      released[i] = Bound::kFree;
      any_released = true;
    }
  }
  if (any_released) {
    VecX candidate = polished, g_candidate;
    if (SolveOnFreeSet(a, tau, lo, hi, released, &candidate) &&
        MultipliersValid(a, tau, released, candidate, tol, &g_candidate)) {
      polished = candidate;
    }
  }
  *u = polished;
  return true;
}

// Residual guard: the regularisation and dlib's stopping rule can leave a QP answer a hair worse in
// residual than the clipped command where clipping happens to be optimal; never deliver less.
VecX NoWorseThan(const Mat6X& a, const Vec6& tau, const VecX& u, const VecX& clipped) {
  return (a * u - tau).squaredNorm() <= (a * clipped - tau).squaredNorm() ? u : clipped;
}

// min ||A u - tau||^2 + reg ||u||^2 over lo <= u <= hi by dlib's box-constrained QP (coordinate
// descent, then Nesterov's accelerated projected gradient), warm-started from the clipped
// pseudoinverse command; in dlib's form 0.5 u'Qu + c'u with Q = 2 (A'A + reg I), c = -2 A' tau.
// dlib runs in growing chunks with a polish after each: the active set is usually right long before
// dlib's own stopping rule holds, and the polish then certifies the exact optimum. If neither the
// polish nor dlib's rule succeeds within kQpMaxIterations, the clipped command stands.
VecX ConstrainedCommand(const Mat6X& a, const Vec6& tau, const VecX& lo, const VecX& hi,
                        const VecX& clipped) {
  const Eigen::Index n = a.cols();
  const MatX ata = a.transpose() * a;
  const double reg = kRegularisation * ata.trace() / static_cast<double>(n);
  // A = 0: every feasible command is optimal, and dlib's step 1/L would divide by zero.
  if (!(reg > 0.0)) return clipped;
  const VecX atau = a.transpose() * tau;

  dlib::matrix<double> q(n, n);
  dlib::matrix<double, 0, 1> c(n), x(n), lower(n), upper(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) q(i, j) = 2.0 * ata(i, j);
    q(i, i) += 2.0 * reg;
    c(i) = -2.0 * atau(i);
    x(i) = clipped(i);
    lower(i) = lo(i);
    upper(i) = hi(i);
  }
  VecX u(n);
  unsigned long spent = 0;
  for (unsigned long chunk = kQpFirstChunk; spent < kQpMaxIterations; chunk *= kQpChunkGrowth) {
    chunk = std::min(chunk, kQpMaxIterations - spent);
    // Returns chunk + 1 when its stopping rule did not hold within `chunk` iterations.
    const unsigned long iterations =
        dlib::solve_qp_box_constrained(q, c, x, lower, upper, kQpTolerance, chunk);
    spent += chunk;
    for (Eigen::Index i = 0; i < n; ++i) u(i) = x(i);
    if (!u.allFinite()) break;
    u = u.cwiseMax(lo).cwiseMin(hi);
    VecX polished = u;
    if (Polish(a, tau, lo, hi, &polished)) return NoWorseThan(a, tau, polished, clipped);
    if (iterations <= chunk) return NoWorseThan(a, tau, u, clipped);
  }
  return clipped;
}

}  // namespace

const char* AllocationName(AllocationMethod m) {
  switch (m) {
    case AllocationMethod::PseudoInverse:
      return "pseudoinverse";
    case AllocationMethod::Weighted:
      return "weighted";
    case AllocationMethod::Constrained:
      return "constrained";
  }
  return "unknown";
}

AllocationMethod ParseAllocation(const std::string& name) {
  for (AllocationMethod m :
       {AllocationMethod::PseudoInverse, AllocationMethod::Weighted, AllocationMethod::Constrained}) {
    if (name == AllocationName(m)) return m;
  }
  throw InputError(fmt::format(
      "unknown allocation method \"{}\" (expected pseudoinverse, weighted or constrained)", name));
}

AllocationCapability ConfigurationCapability(const Mat6X& map) {
  AllocationCapability c;
  Eigen::JacobiSVD<MatX> svd(map, Eigen::ComputeFullU);
  const VecX& sv = svd.singularValues();
  const double tol = 1e-9 * (sv.size() > 0 ? sv(0) : 0.0);
  c.rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) c.rank += sv(i) > tol ? 1 : 0;
  c.uncontrollable = svd.matrixU().rightCols(6 - c.rank);
  for (int j = 0; j < 6; ++j) {
    if (c.rank < 6 && c.uncontrollable.row(j).norm() > 1e-9) c.lost_dofs.push_back(j);
  }
  return c;
}

std::string AllocationCapability::Describe() const {
  if (rank == 6) return "rank 6: every degree of freedom controllable";
  std::string dofs;
  for (std::size_t i = 0; i < lost_dofs.size(); ++i)
    dofs += fmt::format("{}{}", i == 0 ? "" : ", ", kDofNames[lost_dofs[i]]);
  std::string dirs;
  for (Eigen::Index k = 0; k < uncontrollable.cols(); ++k) {
    dirs += " [";
    for (int j = 0; j < 6; ++j) dirs += fmt::format("{}{:.3f}", j == 0 ? "" : " ", uncontrollable(j, k));
    dirs += "]";
  }
  return fmt::format("rank {}: pure {} out of reach; unreachable wrench direction(s) [X Y Z K M N]:{}", rank,
                     dofs.empty() ? "(none)" : dofs, dirs);
}

Allocator::Allocator(const Model& model, AllocationMethod method, const VecX& weights)
    : model_(&model), method_(method), map_(model.thrust_map) {
  lo_ = model.vehicle.command_min_V;
  hi_ = model.vehicle.command_max_V;
  Build(weights);
}

Allocator::Allocator(const Model& model, AllocationMethod method, const VecX& weights,
                     const ThrusterHealth& h, const Vec6& priorities)
    : model_(&model), method_(method), map_(model.thrust_map), priority_(priorities), prioritised_(true) {
  if (!priorities.allFinite() || (priorities.array() <= 0.0).any())
    throw InputError("allocation.priorities: must be 6 positive finite numbers [X Y Z K M N]");
  const int n = static_cast<int>(map_.cols());
  if (h.effectiveness.size() != n || h.fixed_thrust_N.size() != n) {
    throw InputError(fmt::format("allocation: thruster health needs {} entries, got {} and {}", n,
                                 h.effectiveness.size(), h.fixed_thrust_N.size()));
  }
  lo_ = model.vehicle.command_min_V;
  hi_ = model.vehicle.command_max_V;
  aware_ = true;
  for (int i = 0; i < n; ++i) {
    const double e = h.effectiveness(i);
    if (!(e >= 0.0 && e <= 1.0) || !std::isfinite(h.fixed_thrust_N(i))) {
      throw InputError(
          fmt::format("allocation: thruster {} health: effectiveness {} (must be in [0, 1]), fixed "
                      "thrust {} N",
                      i + 1, e, h.fixed_thrust_N(i)));
    }
    fixed_ += model.vehicle.thruster_matrix.col(i) * h.fixed_thrust_N(i);
    has_fixed_ = has_fixed_ || h.fixed_thrust_N(i) != 0.0;
    map_.col(i) *= e;
    if (e == 0.0) {
      lo_(i) = hi_(i) = 0.0;  // a thruster that cannot act is told to do nothing
      disabled_.resize(static_cast<std::size_t>(n), 0);
      disabled_[static_cast<std::size_t>(i)] = 1;
      has_disabled_ = true;
    }
  }
  Build(weights);
}

void Allocator::Build(const VecX& weights) {
  const Mat6X& a = map_;
  const int n = static_cast<int>(a.cols());
  weights_ = weights;
  if (n < 1 || lo_.size() != n || hi_.size() != n) {
    throw InputError(
        fmt::format("allocation: the thrust map has {} columns but the limits have {} and {} entries", n,
                    lo_.size(), hi_.size()));
  }
  // The fault-aware allocator weights the residual by S: (S A)^+ S in place of A^+. With full rank
  // the weighting changes nothing (the residual is zero); it decides where a deficit falls.
  const Mat6X sa = prioritised_ ? Mat6X(priority_.asDiagonal() * a) : a;
  if (method_ == AllocationMethod::Weighted) {
    // W^-1 A' (A W^-1 A')^+ (Eq. 1.40, with the Gram matrix pseudo-inverted when singular) equals
    // W^-1/2 (A W^-1/2)^+ identically, since B'(B B')^+ = B^+ for any B. The SVD of A W^-1/2 is
    // taken instead of inverting A W^-1 A', whose condition number is the square of it.
    const VecX w_inv_sqrt = CheckedWeights(weights, n).cwiseSqrt().cwiseInverse();
    inverse_ = w_inv_sqrt.asDiagonal() * PseudoInverse(sa * w_inv_sqrt.asDiagonal());
  } else {
    // Constrained starts from the clipped pseudoinverse command, so it needs the same inverse.
    inverse_ = PseudoInverse(sa);
  }
  if (prioritised_) inverse_ = inverse_ * priority_.asDiagonal();
  capability_ = ConfigurationCapability(a);
  if (capability_.rank < 6) unreachable_ = MatX::Identity(6, 6) - a * inverse_;
}

AllocationResult Allocator::Allocate(const Vec6& tau) const {
  AllocationResult r;
  Allocate(tau, &r);
  return r;
}

void Allocator::Allocate(const Vec6& tau, AllocationResult* out) const {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(tau(i))) {
      throw RunError(fmt::format("thrust allocation: demanded wrench tau[{}] ({}) is not finite ({})", i,
                                 kWrenchNames[i], tau(i)));
    }
  }
  const Mat6X& a = map_;
  const VecX& lo = lo_;
  const VecX& hi = hi_;

  AllocationResult& r = *out;
  VecX& u = r.command_V;
  u.resize(inverse_.rows());  // a no-op when the caller reuses `out`: no heap traffic per sample
  // The stuck thrusters' wrench is subtracted only when there is one: results without a fault stay
  // bit for bit (down to the sign of a zero).
  Vec6 shifted;
  if (has_fixed_) shifted = tau - fixed_;
  const Vec6& demand = has_fixed_ ? shifted : tau;
  u.noalias() = inverse_ * demand;
  if (!u.allFinite()) {
    // A finite but enormous demand (~1e308) overflows the product to inf - inf = NaN; scaled, it
    // overflows at most to +-inf, which clips to a limit like any other oversized command.
    const double scale = tau.cwiseAbs().maxCoeff();
    u.noalias() = inverse_ * (demand / scale);
    u *= scale;
  }
  bool clipped = false;
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    const double c = std::clamp(u(j), lo(j), hi(j));
    clipped = clipped || c != u(j);
    u(j) = c;
  }
  // Within the limits, the pseudoinverse command already is the exact optimum the regularised QP
  // only approximates (least squares, minimum norm among the least-squares commands): keep it.
  if (method_ == AllocationMethod::Constrained && clipped) {
    u = prioritised_
            ? ConstrainedCommand(priority_.asDiagonal() * a, priority_.asDiagonal() * demand, lo, hi, u)
            : ConstrainedCommand(a, demand, lo, hi, u);
  }
  r.delivered.noalias() = a * u;
  if (has_fixed_) r.delivered += fixed_;
  r.unmet = tau - r.delivered;
  if (capability_.rank < 6) {
    r.unreachable.noalias() = unreachable_ * demand;
  } else {
    r.unreachable.setZero();
  }
  if (!has_disabled_) {
    r.saturated =
        ((u - lo).array() <= kSaturationTolerance).any() || ((hi - u).array() <= kSaturationTolerance).any();
  } else {
    // A thruster held at [0, 0] because it cannot act is not saturated.
    r.saturated = false;
    for (Eigen::Index j = 0; j < u.size(); ++j) {
      if (disabled_[static_cast<std::size_t>(j)]) continue;
      r.saturated =
          r.saturated || u(j) - lo(j) <= kSaturationTolerance || hi(j) - u(j) <= kSaturationTolerance;
    }
  }
}

}  // namespace rovbench
