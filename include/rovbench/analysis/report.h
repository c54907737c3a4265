// Everything `rovbench analyze` reports about one linear model, computed in one call.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "rovbench/analysis/frequency.h"
#include "rovbench/analysis/interaction.h"
#include "rovbench/analysis/properties.h"

namespace rovbench {

struct AnalysisOptions {
  double rank_tolerance = 1e-10;               ///< relative SVD tolerance of the rank tests
  VecX dominance_grid = Logspace(-5, 2, 100);  ///< [rad/s], Sect. 4.6.1's grid
  VecX sigma_grid = Logspace(-1, 2, 200);      ///< [rad/s], Fig. 4.18's grid
  double scaling_frequency_rad_s = 0.38;       ///< the book's design frequency
};

struct LinearAnalysis {
  StateSpace model;
  std::string description;         ///< what model this is, in words
  std::vector<std::string> notes;  ///< caveats (saturation ignored, singular A, ...)
  ModalAnalysis modes;
  std::vector<std::complex<double>> transmission_zeros;
  RankResult controllability, observability;
  std::vector<PbhResult> pbh;
  double condition_number = 0.0;  ///< of A, 2-norm (+inf when singular)
  int minimal_order = 0;          ///< order of the minimal realisation
  TransferFunction transfer_function;
  // Interaction (square models only: p == m, continuous time).
  bool square = false;
  bool dominance_available = false;  ///< false when a diagonal element of G vanishes
  DominanceRatios dominance;
  SigmaResult sigma;
  double sigma_peak_w_rad_s = 0.0;  ///< frequency of the largest condition number of G(jw)
  double sigma_peak_condition = 0.0;
  std::vector<Scaling> scalings;  ///< Edmunds, one-norm, Perron-Frobenius at the design frequency
};

/// Runs every analysis on `ss` (validated first). Frequencies at poles of a marginally stable
/// model (an eigenvalue at 0 and a grid that avoids it) are fine; a grid point exactly on a pole
/// is a RunError.
LinearAnalysis AnalyzeLinearModel(const StateSpace& ss, const std::string& description,
                                  const AnalysisOptions& options = {});

}  // namespace rovbench
