// Loop interaction of a square transfer-function matrix (book Sect. 4.6.1): direct Nyquist array
// with Gershgorin discs (Fig. 4.17), row and column dominance ratios over frequency and their
// 2-norms, and design scaling at one frequency (Edmunds, one-norm and Perron-Frobenius) giving
// diagonal pre- and post-compensators and, where the method gives one, an input/output pairing.
#pragma once

#include <string>
#include <vector>

#include "rovbench/analysis/frequency.h"

namespace rovbench {

/// Row and column dominance ratios of G(j w) over a grid:
///   row_i(w) = sum_{j != i} |G_ij| / |G_ii|,  col_j(w) = sum_{i != j} |G_ij| / |G_jj|.
/// `row` and `col` are N x n (one row per frequency); the norms are the Frobenius norms of those
/// matrices (the book's "two-norm values", 3.21e3 and 7.58e5 on Eq. 4.2).
struct DominanceRatios {
  VecX w_rad_s;
  MatX row, col;
  double row_norm = 0.0, col_norm = 0.0;
};
DominanceRatios Dominance(const std::vector<MatXc>& G, const VecX& w_rad_s);

/// Gershgorin discs on the diagonal of the direct Nyquist array: centre G_ii(j w), row radius
/// sum_{j != i} |G_ij(j w)|, column radius sum_{j != i} |G_ji(j w)|. Each matrix is n x N.
struct GershgorinBands {
  VecX w_rad_s;
  MatXc centre;
  MatX row_radius, col_radius;
};
GershgorinBands Gershgorin(const std::vector<MatXc>& G, const VecX& w_rad_s);

enum class ScalingMethod { Edmunds, OneNorm, PerronFrobenius };
const char* ScalingName(ScalingMethod m);
ScalingMethod ParseScaling(const std::string& name);  ///< "edmunds", "one-norm", "perron-frobenius"

/// A design scaling of a square G at one frequency: the scaled plant is
///   G_s = diag(pre) * G * P * diag(post),
/// where P is the permutation matrix of `pairing` (input pairing[i] drives output i; the
/// identity when the method gives no pairing). A controller K_s designed for G_s is used on the
/// plant as u = P diag(post) K_s diag(pre) e.
struct Scaling {
  ScalingMethod method;
  double w_rad_s = 0.0;               ///< design frequency
  VecX pre, post;                     ///< positive diagonal compensators (n)
  std::vector<int> pairing;           ///< input index (0-based) paired with each output
  double row_dominance_before = 0.0;  ///< max_i row_i(w0) of G as given
  double row_dominance_after = 0.0;   ///< max_i row_i(w0) of G_s
  double col_dominance_before = 0.0;  ///< max_j col_j(w0) of G as given
  double col_dominance_after = 0.0;   ///< max_j col_j(w0) of G_s
  double measure_before = 0.0;        ///< the measure the method minimises, of G as paired
  double measure_after = 0.0;         ///< the same of G_s (never larger)
};

/// Scales G(j w0) (n x n, complex) by the method named (docs/analysis.md):
/// - PerronFrobenius: pairing by maximum diagonal product, then the diagonal similarity
///   D^-1 G_p D with D the right Perron vector of Z = diag(|g_ii|)^-1 |G_p - diag G_p|; every row
///   dominance ratio then equals the Perron root rho(Z), the minimum of the largest row ratio over
///   all diagonal similarities (Collatz-Wielandt). Measure: the largest row ratio.
/// - OneNorm: the same pairing, the similarity from the left Perron vector: every column ratio
///   equals rho(Z), the minimum of the induced 1-norm of the normalised interaction matrix.
///   Measure: the largest column ratio.
/// - Edmunds: the same pairing, then alternate row and column normalisation (Sinkhorn-Knopp) of
///   |G_p|^2 until it is doubly stochastic; this minimises sum_ij |g_ij|^2 x_i y_j over positive
///   x, y with prod x = prod y = 1 (Marshall-Olkin), the measure reported.
/// The pairing maximises prod_i |g_{i, pairing[i]}| by enumeration (n <= 8; InputError above).
Scaling DesignScaling(const MatXc& G_w0, double w0_rad_s, ScalingMethod method);

/// The Perron root (spectral radius) of an entrywise non-negative square matrix and its
/// non-negative right eigenvector (normalised to unit max entry).
double PerronRoot(const MatX& nonnegative, VecX* right_vector = nullptr);

}  // namespace rovbench
