#include "rovbench/analysis/interaction.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "rovbench/common/errors.h"

namespace rovbench {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxPairingSize = 8;  // 8! = 40320 permutations; 9! would already be 362880

// Sinkhorn-Knopp: the brief's tolerance on row and column sums, and the cap after which the
// scaling reached so far is reported (matrices with support but not total support converge only
// like 1/k, their factors diverging).
constexpr double kSinkhornTol = 1e-12;
constexpr int kSinkhornMaxIter = 10000;

// A Perron vector entry below this (relative to its largest, 1) is taken as zero: Z is then
// (numerically) reducible and the similarity D^-1 G D would need an infinite factor.
constexpr double kPerronFloor = 1e-12;
// Perturbation Z + eps * max(Z) * ones used for such Z: it is irreducible, so its Perron vector d
// is strictly positive (and finite factors exist). The row ratios of Z under d are then
// rho_eps - eps * max(Z) * sum(d) / d_i <= rho_eps: no longer all equal, but their maximum is
// within the perturbation of rho(Z), the infimum, which for reducible Z need not be attained.
constexpr double kIrreducibleEps = 1e-12;

void CheckSquareFinite(const MatXc& g, const std::string& what) {
  if (g.rows() == 0 || g.rows() != g.cols()) {
    throw InputError(fmt::format("{}: G must be square and non-empty, got {}x{}", what, g.rows(), g.cols()));
  }
  for (Eigen::Index i = 0; i < g.rows(); ++i) {
    for (Eigen::Index j = 0; j < g.cols(); ++j) {
      if (!std::isfinite(g(i, j).real()) || !std::isfinite(g(i, j).imag())) {
        throw RunError(fmt::format("{}: G({},{}) is not finite", what, i + 1, j + 1));
      }
    }
  }
}

void CheckGrid(const std::vector<MatXc>& G, const VecX& w, const std::string& what) {
  if (G.empty()) throw InputError(fmt::format("{}: no frequencies", what));
  if (static_cast<Eigen::Index>(G.size()) != w.size()) {
    throw InputError(fmt::format("{}: {} response matrices for {} frequencies", what, G.size(), w.size()));
  }
  for (size_t k = 0; k < G.size(); ++k) {
    if (!std::isfinite(w(static_cast<Eigen::Index>(k)))) {
      throw InputError(fmt::format("{}: frequency {} is not finite", what, k + 1));
    }
    if (G[k].rows() != G.front().rows() || G[k].cols() != G.front().cols()) {
      throw InputError(fmt::format("{}: G is {}x{} at frequency 1 but {}x{} at frequency {}", what,
                                   G.front().rows(), G.front().cols(), G[k].rows(), G[k].cols(), k + 1));
    }
    CheckSquareFinite(G[k], fmt::format("{} at w = {} rad/s", what, w(static_cast<Eigen::Index>(k))));
  }
}

// sum_{j != i} |g_ij| (rows) or sum_{i != j} |g_ij| (columns).
VecX OffDiagonalRowSums(const MatX& mag) {
  VecX s = mag.rowwise().sum() - mag.diagonal();
  return s.cwiseMax(0.0);  // the subtraction may round below zero for a diagonal matrix
}
VecX OffDiagonalColSums(const MatX& mag) { return OffDiagonalRowSums(mag.transpose()); }

// A zero diagonal element with something beside it has no dominance at all: +inf, never NaN.
double Ratio(double off, double diag) {
  if (diag > 0.0) return off / diag;
  return off > 0.0 ? kInf : 0.0;
}

double MaxRatio(const VecX& off, const VecX& diag) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < off.size(); ++i) m = std::max(m, Ratio(off(i), diag(i)));
  return m;
}

double MaxRowRatio(const MatXc& g) {
  const MatX mag = g.cwiseAbs();
  return MaxRatio(OffDiagonalRowSums(mag), mag.diagonal());
}
double MaxColRatio(const MatXc& g) {
  const MatX mag = g.cwiseAbs();
  return MaxRatio(OffDiagonalColSums(mag), mag.diagonal());
}

// The permutation maximising prod_i |g_{i, p(i)}|, by exhaustive search over sums of logs. Ties
// keep the earliest permutation in lexicographic order, so a G that is already best paired keeps
// the identity.
std::vector<int> MaxProductPairing(const MatXc& g) {
  const int n = static_cast<int>(g.rows());
  if (n > kMaxPairingSize) {
    throw InputError(
        fmt::format("design scaling: the pairing is found by enumerating permutations, which is "
                    "limited to n <= {}; G is {}x{}",
                    kMaxPairingSize, n, n));
  }
  MatX log_mag(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(g(i, j));
      log_mag(i, j) = a > 0.0 ? std::log(a) : -kInf;
    }
  }
  std::vector<int> p(n), best;
  std::iota(p.begin(), p.end(), 0);
  double best_sum = -kInf;
  do {
    double s = 0.0;
    for (int i = 0; i < n && s > -kInf; ++i) s += log_mag(i, p[i]);
    if (s > best_sum) {
      best_sum = s;
      best = p;
    }
  } while (std::next_permutation(p.begin(), p.end()));
  if (best.empty()) {
    throw RunError(
        fmt::format("design scaling: every pairing of inputs and outputs puts a zero on the diagonal "
                    "(this {0}x{0} G is structurally singular at this frequency); no diagonal scaling "
                    "can make it dominant",
                    n));
  }
  return best;
}

// Columns of G reordered so that column i is input pairing[i]: G_p = G P.
MatXc Permuted(const MatXc& g, const std::vector<int>& pairing) {
  MatXc gp(g.rows(), g.cols());
  for (Eigen::Index i = 0; i < g.cols(); ++i) gp.col(i) = g.col(pairing[static_cast<size_t>(i)]);
  return gp;
}

// exp(mean(log v)), without overflow for widely spread factors.
double GeometricMean(const VecX& v) { return std::exp(v.array().log().mean()); }

// Right Perron vector of Z made strictly positive; see kPerronFloor and kIrreducibleEps.
VecX PositivePerronVector(const MatX& z) {
  VecX v;
  PerronRoot(z, &v);
  if (v.minCoeff() > kPerronFloor) return v;
  const double zmax = z.maxCoeff();
  const MatX perturbed = z + MatX::Constant(z.rows(), z.cols(), kIrreducibleEps * zmax);
  PerronRoot(perturbed, &v);
  if (!(v.minCoeff() > 0.0)) {
    throw RunError(
        "design scaling: could not find a strictly positive Perron vector of the interaction matrix");
  }
  return v;
}

// The similarity D^-1 G_p D: pre = 1 ./ d, post = d, with d normalised to geometric mean 1 so
// that pre and post are reciprocal and neither is needlessly large.
void SimilarityFrom(const VecX& d, Scaling* s) {
  const VecX dn = d / GeometricMean(d);
  s->post = dn;
  s->pre = dn.cwiseInverse();
}

// Perron-Frobenius: Z_ij = |g_ij| / |g_ii| (i != j); the row ratios of D^-1 G_p D are
// (Z d)_i / d_i, all equal to rho(Z) when d is the right Perron vector of Z.
void PerronFrobeniusScaling(const MatXc& gp, Scaling* s) {
  const MatX mag = gp.cwiseAbs();
  MatX z = mag.diagonal().cwiseInverse().asDiagonal() * mag;
  z.diagonal().setZero();
  SimilarityFrom(PositivePerronVector(z), s);
}

// One-norm: the column ratios of D^-1 G_p D are d_j sum_i (1/d_i) W_ij with W_ij = |g_ij| / |g_jj|
// (i != j), all equal to rho when y = 1 ./ d is the left Perron vector of W. W = diag|g| Z
// diag|g|^-1 is similar to Z, so rho(W) = rho(Z) and y_i = l_i / |g_ii| for the left Perron vector
// l of Z: the "similarity from the left Perron vector". Using W^T directly avoids the detour.
void OneNormScaling(const MatXc& gp, Scaling* s) {
  const MatX mag = gp.cwiseAbs();
  MatX w = mag * mag.diagonal().cwiseInverse().asDiagonal();
  w.diagonal().setZero();
  const VecX y = PositivePerronVector(w.transpose());
  SimilarityFrom(y.cwiseInverse(), s);
}

// sum_ij a_ij x_i y_j / (prod x prod y)^(1/n): invariant under x -> c x and y -> c y, so before
// (x = y = 1) and after (the Sinkhorn factors) compare directly.
double EdmundsMeasure(const MatX& a, const VecX& x, const VecX& y) {
  const double n = static_cast<double>(a.rows());
  const double log_norm = (x.array().log().sum() + y.array().log().sum()) / n;
  return (x.asDiagonal() * a * y.asDiagonal()).sum() * std::exp(-log_norm);
}

// Sinkhorn-Knopp on a = |G_p|^2. Each half-step minimises the measure over one factor with the
// other fixed, so the measure never increases. G_p has a non-zero diagonal (the pairing), so
// every row and column of a has a positive entry and the updates stay finite.
void EdmundsScaling(const MatXc& gp, Scaling* s) {
  const MatX a = gp.cwiseAbs2();
  const Eigen::Index n = a.rows();
  VecX x = VecX::Ones(n), y = VecX::Ones(n);
  for (int it = 0; it < kSinkhornMaxIter; ++it) {
    x = (a * y).cwiseInverse();
    y = (a.transpose() * x).cwiseInverse();
    if (!x.allFinite() || !y.allFinite() || !(x.minCoeff() > 0.0) || !(y.minCoeff() > 0.0)) {
      throw RunError(
          fmt::format("design scaling (edmunds): the Sinkhorn-Knopp factors left the positive finite "
                      "range after {} iterations; |G|^2 cannot be balanced",
                      it + 1));
    }
    // After the column step the column sums are 1 up to rounding; the row sums tell convergence.
    const VecX rows = x.asDiagonal() * a * y;
    if ((rows.array() - 1.0).abs().maxCoeff() <= kSinkhornTol) break;
  }
  // x -> c x, y -> y / c keeps x_i a_ij y_j; c balances the geometric means of pre and post.
  const double c = std::sqrt(GeometricMean(y) / GeometricMean(x));
  s->pre = (c * x).cwiseSqrt();
  s->post = (y / c).cwiseSqrt();
  s->measure_before = EdmundsMeasure(a, VecX::Ones(n), VecX::Ones(n));
  s->measure_after = EdmundsMeasure(a, x, y);
}

MatXc Scaled(const MatXc& gp, const Scaling& s) { return s.pre.asDiagonal() * gp * s.post.asDiagonal(); }

}  // namespace

DominanceRatios Dominance(const std::vector<MatXc>& G, const VecX& w_rad_s) {
  CheckGrid(G, w_rad_s, "dominance");
  const Eigen::Index n = G.front().rows(), N = w_rad_s.size();
  DominanceRatios d;
  d.w_rad_s = w_rad_s;
  d.row.resize(N, n);
  d.col.resize(N, n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const MatX mag = G[static_cast<size_t>(k)].cwiseAbs();
    const VecX rows = OffDiagonalRowSums(mag), cols = OffDiagonalColSums(mag);
    for (Eigen::Index i = 0; i < n; ++i) {
      // A ratio of inf would make the norms meaningless: say which element is zero instead.
      if (!(mag(i, i) > 0.0) && n > 1) {
        throw RunError(
            fmt::format("dominance: G({0},{0}) = 0 at w = {1} rad/s, so the dominance ratios of "
                        "row and column {0} are undefined; pair inputs and outputs first",
                        i + 1, w_rad_s(k)));
      }
      d.row(k, i) = Ratio(rows(i), mag(i, i));
      d.col(k, i) = Ratio(cols(i), mag(i, i));
    }
  }
  d.row_norm = d.row.norm();
  d.col_norm = d.col.norm();
  return d;
}

GershgorinBands Gershgorin(const std::vector<MatXc>& G, const VecX& w_rad_s) {
  CheckGrid(G, w_rad_s, "gershgorin");
  const Eigen::Index n = G.front().rows(), N = w_rad_s.size();
  GershgorinBands b;
  b.w_rad_s = w_rad_s;
  b.centre.resize(n, N);
  b.row_radius.resize(n, N);
  b.col_radius.resize(n, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const MatXc& g = G[static_cast<size_t>(k)];
    const MatX mag = g.cwiseAbs();
    b.centre.col(k) = g.diagonal();
    b.row_radius.col(k) = OffDiagonalRowSums(mag);
    b.col_radius.col(k) = OffDiagonalColSums(mag);
  }
  return b;
}

const char* ScalingName(ScalingMethod m) {
  switch (m) {
    case ScalingMethod::Edmunds:
      return "edmunds";
    case ScalingMethod::OneNorm:
      return "one-norm";
    case ScalingMethod::PerronFrobenius:
      return "perron-frobenius";
  }
  return "unknown";
}

ScalingMethod ParseScaling(const std::string& name) {
  for (const ScalingMethod m :
       {ScalingMethod::Edmunds, ScalingMethod::OneNorm, ScalingMethod::PerronFrobenius}) {
    if (name == ScalingName(m)) return m;
  }
  throw InputError(
      fmt::format("unknown scaling method '{}' (valid: edmunds, one-norm, perron-frobenius)", name));
}

double PerronRoot(const MatX& z, VecX* right_vector) {
  if (z.rows() == 0 || z.rows() != z.cols()) {
    throw InputError(
        fmt::format("Perron root: the matrix must be square and non-empty, got {}x{}", z.rows(), z.cols()));
  }
  if (!z.allFinite() || z.minCoeff() < 0.0) {
    throw InputError("Perron root: the matrix must be entrywise non-negative and finite");
  }
  const Eigen::Index n = z.rows();
  if (z.maxCoeff() == 0.0) {
    if (right_vector) *right_vector = VecX::Ones(n);  // every vector is a Perron vector of 0
    return 0.0;
  }
  // rho is an eigenvalue of a non-negative matrix and no eigenvalue has a larger real part.
  const Eigen::EigenSolver<MatX> es(z, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) throw RunError("Perron root: the eigenvalue iteration did not converge");
  double rho = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) rho = std::max(rho, es.eigenvalues()(i).real());
  if (!right_vector) return rho;

  // Inverse iteration with sigma just above rho: (sigma I - Z)^-1 = sum_k Z^k / sigma^(k+1) is
  // entrywise non-negative with a positive diagonal, so from a positive start the iterates stay
  // positive, and they converge to the Perron vector by the factor (sigma - rho) / (sigma - |l2|)
  // per step. This also handles reducible Z (the limit then may have zero entries), where the
  // eigenvector EigenSolver returns for a repeated rho can have mixed signs.
  const double scale = std::max(rho, z.cwiseAbs().rowwise().sum().maxCoeff());
  const double sigma = rho + 1e-10 * scale;
  const Eigen::PartialPivLU<MatX> lu(sigma * MatX::Identity(n, n) - z);
  VecX v = VecX::Ones(n);
  for (int it = 0; it < 100; ++it) {
    VecX next = lu.solve(v);
    next = next.cwiseMax(0.0);  // rounding noise in entries whose limit is zero
    const double m = next.maxCoeff();
    if (!(m > 0.0) || !std::isfinite(m)) {
      throw RunError("Perron root: the inverse iteration for the Perron vector broke down");
    }
    next /= m;
    const double change = (next - v).cwiseAbs().maxCoeff();
    v = next;
    if (change <= 1e-15) break;
  }
  *right_vector = v;
  return rho;
}

Scaling DesignScaling(const MatXc& G_w0, double w0_rad_s, ScalingMethod method) {
  if (!std::isfinite(w0_rad_s) || w0_rad_s < 0.0) {
    throw InputError(
        fmt::format("design scaling: the design frequency must be finite and >= 0, got {} rad/s", w0_rad_s));
  }
  CheckSquareFinite(G_w0, fmt::format("design scaling at w = {} rad/s", w0_rad_s));
  const Eigen::Index n = G_w0.rows();

  Scaling s;
  s.method = method;
  s.w_rad_s = w0_rad_s;
  s.pairing = MaxProductPairing(G_w0);
  const MatXc gp = Permuted(G_w0, s.pairing);

  switch (method) {
    case ScalingMethod::PerronFrobenius:
      PerronFrobeniusScaling(gp, &s);
      break;
    case ScalingMethod::OneNorm:
      OneNormScaling(gp, &s);
      break;
    case ScalingMethod::Edmunds:
      EdmundsScaling(gp, &s);
      break;
  }
  if (!s.pre.allFinite() || !s.post.allFinite()) {
    throw RunError(
        fmt::format("design scaling ({}): the scaling factors are not finite", ScalingName(method)));
  }

  const auto measure = [&](const MatXc& g) {
    return method == ScalingMethod::PerronFrobenius ? MaxRowRatio(g) : MaxColRatio(g);
  };
  if (method != ScalingMethod::Edmunds) {
    s.measure_before = measure(gp);
    s.measure_after = measure(Scaled(gp, s));
  }
  // The optimum can come out a rounding error above an already optimal G_p (or above it by the
  // perturbation used for reducible Z); the header promises "never larger", so keep G_p then.
  if (!(s.measure_after <= s.measure_before)) {
    s.pre = VecX::Ones(n);
    s.post = VecX::Ones(n);
    s.measure_after = s.measure_before;
  }

  const MatXc gs = Scaled(gp, s);
  s.row_dominance_before = MaxRowRatio(G_w0);
  s.col_dominance_before = MaxColRatio(G_w0);
  s.row_dominance_after = MaxRowRatio(gs);
  s.col_dominance_after = MaxColRatio(gs);
  return s;
}

}  // namespace rovbench
