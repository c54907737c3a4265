// `rovbench analyze` reports: plain text, JSON and Markdown renderings of a LinearAnalysis.
//
// JSON keys (stable; tests and scripts rely on them): "description", "notes", "states", "inputs",
// "outputs", "A", "B", "C", "D" (lists of rows), "eigenvalues" and "transmission_zeros" (lists of
// [re, im]), "modes" (eigenvalue, natural_frequency_rad_s, damping_ratio, time_constant_s),
// "stability", "controllability_rank", "observability_rank", "rank_tolerance", "pbh",
// "condition_number" (null when infinite), "minimal_order", "transfer_function" {"den", "num"},
// and for square models "dominance" {"row_norm", "col_norm"}, "condition_number_peak"
// {"w_rad_s", "value"}, "scalings" (method, w_rad_s, pre, post, pairing, before/after figures).
#pragma once

#include <string>

#include "rovbench/analysis/report.h"

namespace rovbench {

std::string ReportText(const LinearAnalysis& a);
std::string ReportJson(const LinearAnalysis& a);
std::string ReportMarkdown(const LinearAnalysis& a);

}  // namespace rovbench
