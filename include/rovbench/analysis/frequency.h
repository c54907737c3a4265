// Transfer functions and frequency responses of a linear model, and zero-order-hold
// discretisation.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "rovbench/analysis/state_space.h"

namespace rovbench {

using MatXc = Eigen::MatrixXcd;

/// Numerators and the common denominator of G(s) = C (sI - A)^-1 B + D, as MATLAB's ss2tf gives
/// them: den = det(sI - A) (n+1 coefficients, highest power first, den(0) = 1), and for each
/// output i and input j num[i][j] with n+1 coefficients, so G_ij(s) = num[i][j](s) / den(s).
struct TransferFunction {
  std::vector<std::vector<VecX>> num;  ///< [output][input], each of size n+1
  VecX den;                            ///< size n+1
};
TransferFunction ToTransferFunction(const StateSpace& ss);

/// n log-spaced points from 10^lo to 10^hi (MATLAB's logspace).
VecX Logspace(double lo, double hi, int n);

/// Throws InputError naming `what` if the grid is empty, not finite, not strictly increasing,
/// or has a non-positive frequency.
void ValidateFrequencyGrid(const VecX& w_rad_s, const std::string& what);

/// G(j w) = C (j w I - A)^-1 B + D at each frequency (p x m complex). Continuous-time models only;
/// a frequency at an eigenvalue of A throws RunError naming it.
std::vector<MatXc> FrequencyResponse(const StateSpace& ss, const VecX& w_rad_s);

/// Singular values of G(j w) (min(p, m) x N, descending in each column) and the condition number
/// sigma_max / sigma_min over frequency (Fig. 4.18).
struct SigmaResult {
  VecX w_rad_s;
  MatX singular_values;
  VecX condition_number;
};
SigmaResult SingularValuesOverFrequency(const StateSpace& ss, const VecX& w_rad_s);

/// Zero-order-hold discretisation with period Ts [s]: [Ad Bd; 0 I] = expm([A B; 0 0] Ts);
/// C and D unchanged. Throws InputError for Ts <= 0 or a model already discrete.
StateSpace DiscretizeZoh(const StateSpace& ss, double Ts);

}  // namespace rovbench
