// Structural properties of a linear model: modes, transmission zeros, controllability and
// observability (rank and PBH), condition number, minimal realisation. Free functions returning
// plain results (the book does these with MATLAB's eig, tzero, ctrb/obsv, cond, minreal; Sect. 4.1).
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "rovbench/analysis/state_space.h"

namespace rovbench {

/// One eigenvalue of A with its continuous-time characteristics.
struct Mode {
  std::complex<double> eigenvalue;  ///< [1/s]
  double natural_frequency_rad_s;   ///< |lambda|
  double damping_ratio;             ///< -Re(lambda) / |lambda| (1 for lambda = 0 by convention: see docs)
  double time_constant_s;           ///< -1 / Re(lambda) for Re < 0; +inf otherwise
};

enum class Stability { AsymptoticallyStable, MarginallyStable, Unstable };

/// "asymptotically stable", "marginally stable" or "unstable", as the reports and bindings print it.
const char* StabilityName(Stability s);

struct ModalAnalysis {
  std::vector<Mode> modes;  ///< sorted by real part, then imaginary part
  Stability stability;
  std::string verdict;  ///< one sentence, e.g. "marginally stable: 1 eigenvalue at 0 (|Re| <= 1e-9)"
};

/// Eigenvalues of A (n x n) with damping ratio, natural frequency and time constant. An eigenvalue
/// with |Re| <= tol * max(1, |lambda|max) counts as on the imaginary axis; such eigenvalues make the
/// verdict marginally stable if they are semisimple (geometric = algebraic multiplicity),
/// unstable otherwise.
ModalAnalysis AnalyzeModes(const MatX& A, double tol = 1e-9);

/// Transmission zeros of (A, B, C, D), square or not (SLICOT AB08ND: the Rosenbrock system pencil
/// reduced to a regular pencil, Emami-Naeini & Van Dooren 1982). Continuous and discrete alike.
std::vector<std::complex<double>> TransmissionZeros(const StateSpace& ss);

/// Rank of a matrix by SVD: singular values above tol * sigma_max count (relative tolerance).
struct RankResult {
  int rank = 0;
  int full = 0;            ///< the rank that "full" means here (n)
  double tolerance = 0.0;  ///< the relative tolerance used
  VecX singular_values;
};

/// Controllability matrix [B AB ... A^(n-1) B] and its rank. Each block is normalised to unit
/// 2-norm before the SVD so that badly scaled powers of A do not swamp the tolerance.
RankResult ControllabilityRank(const MatX& A, const MatX& B, double tol = 1e-10);
/// Observability matrix [C; CA; ...; CA^(n-1)], the same way.
RankResult ObservabilityRank(const MatX& A, const MatX& C, double tol = 1e-10);

/// Popov-Belevitch-Hautus test for one eigenvalue: rank [lambda I - A, B] and rank [lambda I - A; C].
struct PbhResult {
  std::complex<double> eigenvalue;
  int controllability_rank = 0;  ///< of [lambda I - A, B]
  int observability_rank = 0;    ///< of [lambda I - A; C]
  bool controllable = false;     ///< rank == n
  bool observable = false;
};
/// The PBH test at every eigenvalue of A (distinct eigenvalues, within tol of each other merged).
std::vector<PbhResult> PbhTest(const MatX& A, const MatX& B, const MatX& C, double tol = 1e-10);

/// 2-norm condition number sigma_max / sigma_min; +inf when sigma_min is exactly 0.
double ConditionNumber(const MatX& A);

/// Minimal realisation: uncontrollable and unobservable modes removed (SLICOT TB01PD, orthogonal
/// staircase reductions), with the relative rank tolerance `tol` (0: sqrt(eps), MATLAB minreal's
/// default; SLICOT's own default, n^2 eps, is below the staircase's rounding and keeps exactly
/// cancelled modes in about 1 random case in 10). State names are lost (the states are new
/// coordinates) and become x1..xr; inputs and outputs keep their names.
StateSpace MinimalRealization(const StateSpace& ss, double tol = 0.0);

}  // namespace rovbench
