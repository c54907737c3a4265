#include "rovbench/identification/free_decay.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>
#include <unsupported/Eigen/NonLinearOptimization>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

// Parameters in the fit: [m_a, D_L, D_Q, x0, v0], some held.
constexpr int kParams = 5;
using Deriv = Eigen::Matrix<double, kParams, 1>;
using AD = Eigen::AutoDiffScalar<Deriv>;

template <typename S>
void Step(S& x, S& v, const S& inertia, const S& dl, const S& dq, double k, double h) {
  auto acc = [&](const S& xs, const S& vs) {
    using std::abs;
    return -(dl * vs + dq * abs(vs) * vs + k * xs) / inertia;
  };
  const S k1x = v, k1v = acc(x, v);
  const S k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
  const S k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
  const S k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
  x = x + (h / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
  v = v + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

template <typename S>
std::vector<S> Simulate(const VecX& t, double m, double k, const S& ma, const S& dl, const S& dq, const S& x0,
                        const S& v0, int substeps) {
  std::vector<S> out(static_cast<std::size_t>(t.size()));
  S x = x0, v = v0;
  const S inertia = m + ma;
  out[0] = x;
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    const double h = (t(i) - t(i - 1)) / substeps;
    for (int s = 0; s < substeps; ++s) Step(x, v, inertia, dl, dq, k, h);
    out[static_cast<std::size_t>(i)] = x;
  }
  return out;
}

// The free parameters map into the full set; held ones keep their values.
struct Fit {
  const VecX& t;
  const VecX& y;
  const FreeDecayRig& rig;
  Eigen::Matrix<double, kParams, 1> full;  // current full parameter values
  std::vector<int> free;                   // indices into the full set

  int inputs() const { return static_cast<int>(free.size()); }
  int values() const { return static_cast<int>(t.size()); }

  Eigen::Matrix<AD, kParams, 1> Seeded(const VecX& p) const {
    Eigen::Matrix<AD, kParams, 1> a;
    for (int i = 0; i < kParams; ++i) a(i) = AD(full(i), Deriv::Zero());
    for (std::size_t j = 0; j < free.size(); ++j) {
      a(free[j]) = AD(p(static_cast<Eigen::Index>(j)), Deriv::Unit(static_cast<Eigen::Index>(j)));
    }
    return a;
  }
  int operator()(const VecX& p, VecX& fvec) const {
    const auto a = Seeded(p);
    const auto sim = Simulate<AD>(t, rig.inertia, rig.stiffness, a(0), a(1), a(2), a(3), a(4), 4);
    for (Eigen::Index i = 0; i < t.size(); ++i) fvec(i) = sim[static_cast<std::size_t>(i)].value() - y(i);
    return 0;
  }
  int df(const VecX& p, MatX& jac) const {
    const auto a = Seeded(p);
    const auto sim = Simulate<AD>(t, rig.inertia, rig.stiffness, a(0), a(1), a(2), a(3), a(4), 4);
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      for (int j = 0; j < inputs(); ++j) jac(i, j) = sim[static_cast<std::size_t>(i)].derivatives()(j);
    }
    return 0;
  }
};

const char* LmStatus(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall:
      return "converged (relative reduction of the cost below tolerance)";
    case RelativeErrorTooSmall:
      return "converged (relative change of the parameters below tolerance)";
    case RelativeErrorAndReductionTooSmall:
      return "converged (cost and parameters)";
    case CosinusTooSmall:
      return "converged (residual orthogonal to the Jacobian)";
    case TooManyFunctionEvaluation:
      return "stopped: too many function evaluations";
    case FtolTooSmall:
    case XtolTooSmall:
    case GtolTooSmall:
      return "stopped: tolerance too small for further progress";
    default:
      return "failed";
  }
}

}  // namespace

VecX SimulateFreeDecay(const VecX& t, const FreeDecayRig& rig, double added_mass, double linear_damping,
                       double quadratic_damping, double x0, double v0, int substeps) {
  if (t.size() < 1) throw InputError("free decay: no sample times");
  if (!(rig.inertia + added_mass > 0.0)) throw InputError("free decay: m + m_a must be positive");
  const auto sim = Simulate<double>(t, rig.inertia, rig.stiffness, added_mass, linear_damping,
                                    quadratic_damping, x0, v0, substeps);
  return Eigen::Map<const VecX>(sim.data(), static_cast<Eigen::Index>(sim.size()));
}

FreeDecayEstimate FitFreeDecay(const VecX& t, const VecX& x, const FreeDecayRig& rig,
                               const FreeDecayGuess& guess) {
  if (t.size() != x.size())
    throw InputError(fmt::format("free decay: {} times but {} values", t.size(), x.size()));
  if (t.size() < 10) throw InputError(fmt::format("free decay: needs at least 10 samples, got {}", t.size()));
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t(i)) || !std::isfinite(x(i)))
      throw InputError(fmt::format("free decay: sample {} is not finite", i + 1));
    if (i > 0 && !(t(i) > t(i - 1)))
      throw InputError(fmt::format("free decay: times must increase (sample {})", i + 1));
  }
  if (!(rig.inertia > 0.0) || !std::isfinite(rig.inertia))
    throw InputError("free decay: the rig's inertia must be positive");
  if (!(rig.stiffness >= 0.0) || !std::isfinite(rig.stiffness))
    throw InputError("free decay: the rig's stiffness must be >= 0");

  Fit fit{t, x, rig, {}, {}};
  // The initial velocity from the first two samples; the rest from the guess.
  fit.full << guess.added_mass, guess.linear_damping, guess.quadratic_damping, x(0),
      (x(1) - x(0)) / (t(1) - t(0));
  if (rig.stiffness > 0.0) fit.free.push_back(0);  // with k = 0 the added mass is not identifiable
  if (guess.fit_linear) fit.free.push_back(1);
  if (guess.fit_quadratic) fit.free.push_back(2);
  fit.free.push_back(3);
  fit.free.push_back(4);
  VecX p(fit.inputs());
  for (int j = 0; j < fit.inputs(); ++j) p(j) = fit.full(fit.free[static_cast<std::size_t>(j)]);

  Eigen::LevenbergMarquardt<Fit, double> lm(fit);
  lm.parameters.maxfev = 400;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-14;
  const Eigen::LevenbergMarquardtSpace::Status st = lm.minimize(p);

  FreeDecayEstimate e;
  for (int j = 0; j < fit.inputs(); ++j) fit.full(fit.free[static_cast<std::size_t>(j)]) = p(j);
  e.added_mass = fit.full(0);
  e.linear_damping = fit.full(1);
  e.quadratic_damping = fit.full(2);
  e.x0 = fit.full(3);
  e.v0 = fit.full(4);
  e.iterations = static_cast<int>(lm.iter);
  e.status = LmStatus(st);
  if (!fit.full.allFinite() || !(rig.inertia + e.added_mass > 0.0) ||
      st == Eigen::LevenbergMarquardtSpace::ImproperInputParameters) {
    throw RunError(fmt::format("free decay: the fit failed ({}; m_a = {}, D_L = {}, D_Q = {})", e.status,
                               e.added_mass, e.linear_damping, e.quadratic_damping));
  }
  e.predicted = SimulateFreeDecay(t, rig, e.added_mass, e.linear_damping, e.quadratic_damping, e.x0, e.v0);
  const VecX r = e.predicted - x;
  const double n = static_cast<double>(t.size()), dof = n - fit.inputs();
  e.rms_residual = std::sqrt(r.squaredNorm() / n);
  MatX J(t.size(), fit.inputs());
  fit.df(p, J);
  const MatX cov = (r.squaredNorm() / dof) * (J.transpose() * J).inverse();
  for (int j = 0; j < fit.inputs(); ++j) {
    const double sd = std::sqrt(std::max(0.0, cov(j, j)));
    switch (fit.free[static_cast<std::size_t>(j)]) {
      case 0:
        e.added_mass_std = sd;
        break;
      case 1:
        e.linear_damping_std = sd;
        break;
      case 2:
        e.quadratic_damping_std = sd;
        break;
      default:
        break;
    }
  }
  return e;
}

}  // namespace rovbench
