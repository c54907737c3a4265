#include "rovbench/analysis/report.h"

#include <fmt/format.h>
#include <cmath>

#include "rovbench/common/errors.h"

namespace rovbench {

LinearAnalysis AnalyzeLinearModel(const StateSpace& ss, const std::string& description,
                                  const AnalysisOptions& options) {
  ValidateStateSpace(ss, description);
  LinearAnalysis a;
  a.model = ss;
  a.description = description;
  a.modes = AnalyzeModes(ss.A);
  a.transmission_zeros = TransmissionZeros(ss);
  a.controllability = ControllabilityRank(ss.A, ss.B, options.rank_tolerance);
  a.observability = ObservabilityRank(ss.A, ss.C, options.rank_tolerance);
  a.pbh = PbhTest(ss.A, ss.B, ss.C, options.rank_tolerance);
  a.condition_number = ConditionNumber(ss.A);
  a.minimal_order = MinimalRealization(ss).state_count();
  a.transfer_function = ToTransferFunction(ss);
  if (!std::isfinite(a.condition_number) || a.condition_number > 1e15) {
    a.notes.push_back(
        fmt::format("A is singular to working precision: its condition number ({:.3g}) is rounding noise, "
                    "infinite in exact "
                    "arithmetic (an eigenvalue at 0: no damping in some degree of freedom)",
                    a.condition_number));
  }
  a.square = ss.output_count() == ss.input_count() && ss.sample_time_s == 0.0 && ss.input_count() > 0;
  if (a.square) {
    ValidateFrequencyGrid(options.dominance_grid, "dominance frequency grid");
    ValidateFrequencyGrid(options.sigma_grid, "singular-value frequency grid");
    const VecX w0 = VecX::Constant(1, options.scaling_frequency_rad_s);
    ValidateFrequencyGrid(w0, "scaling frequency");
    a.sigma = SingularValuesOverFrequency(ss, options.sigma_grid);
    Eigen::Index k = 0;
    a.sigma.condition_number.maxCoeff(&k);
    a.sigma_peak_w_rad_s = a.sigma.w_rad_s(k);
    a.sigma_peak_condition = a.sigma.condition_number(k);
    // Dominance ratios divide by the diagonal of G: a structurally zero diagonal element (an
    // input that does not drive its own output at all) leaves them undefined. That is a property
    // of the model, reported, not a failed run.
    try {
      a.dominance = Dominance(FrequencyResponse(ss, options.dominance_grid), options.dominance_grid);
      a.dominance_available = true;
    } catch (const RunError& e) {
      a.notes.push_back(fmt::format("no dominance ratios: {}", e.what()));
    }
    const MatXc g0 = FrequencyResponse(ss, w0).front();
    for (ScalingMethod m : {ScalingMethod::Edmunds, ScalingMethod::OneNorm, ScalingMethod::PerronFrobenius}) {
      try {
        a.scalings.push_back(DesignScaling(g0, options.scaling_frequency_rad_s, m));
      } catch (const RunError& e) {
        a.notes.push_back(fmt::format("no {} scaling: {}", ScalingName(m), e.what()));
      }
    }
  } else {
    a.notes.push_back("not square (outputs != inputs): no interaction analysis or design scaling");
  }
  return a;
}

}  // namespace rovbench
