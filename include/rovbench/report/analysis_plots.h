// PNG figures of the frequency-domain analysis with PLplot (cairo driver): the direct Nyquist
// array with Gershgorin discs (book Fig. 4.17) and the singular values and condition number over
// frequency (Fig. 4.18).
#pragma once

#include <string>
#include <vector>

#include "rovbench/analysis/frequency.h"
#include "rovbench/analysis/interaction.h"

namespace rovbench {

/// An n x n grid of Nyquist curves (Re G_ij(j w), Im G_ij(j w)) over the grid w, n = the size of
/// the square G (for n > 6 the top-left 6x6 block). Around each diagonal element's curve the row
/// Gershgorin disc of `bands` is drawn at every grid frequency; the low-frequency end of each
/// curve is marked. Axis ranges are per panel, from the curve, the origin and (diagonal panels)
/// the discs. Panels are labelled "output / input" from `outputs` and `inputs` (n names each, or
/// empty for y1.. / u1..). Written atomically. Throws InputError if the file cannot be written or
/// the names do not match G, RunError if the data are empty, inconsistent or not finite.
void PlotNyquistArray(const std::vector<MatXc>& G, const VecX& w, const GershgorinBands& bands,
                      const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                      const std::string& png_path, const std::string& title);

/// Two panels over frequency (log axis): the singular values (log-log) and the condition number
/// sigma_max / sigma_min. Written atomically. Throws InputError if the file cannot be written,
/// RunError if the data are empty, inconsistent, not finite or (singular values, frequencies)
/// not positive.
void PlotSingularValues(const SigmaResult& s, const std::string& png_path, const std::string& title);

}  // namespace rovbench
