// Result files of a simulation run.
//
// CSV: header `t,x,y,z,phi,theta,psi,u,v,w,p,q,r,u1,...,un` (SI units: s, m, rad, m/s, rad/s;
// commands in V, saturated), one row per sample, full double precision (%.17g round-trips).
// MAT (MATLAB level 5, matio): `t` (N x 1), `eout` (N x 6 positions and angles) and `bout`
// (N x 6 body velocities) as the book's scripts name them (Sect. 2.7), and `u` (N x n commands).
#pragma once

#include <string>
#include <vector>

#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/simulator.h"

namespace rovbench {

/// `extra_names` / `extra` (one row per name, one column per sample) append further columns after
/// the commands, e.g. the closed-loop reference x_d, ..., psi_d.
void WriteResultCsv(const SimulationResult& r, const std::string& path,
                    const std::vector<std::string>& extra_names = {}, const MatX& extra = MatX());
void WriteResultMat(const SimulationResult& r, const std::string& path);
/// A closed-loop run as CSV: t, the 12 states, the n commands, then x_d, ..., psi_d, then each
/// thruster's thrust F1_N..Fn_N when the plant logged it (thruster models or faults), then the
/// plant's extension states (what `rovbench control --out` writes).
void WriteClosedLoopCsv(const ClosedLoopResult& r, const std::string& path);
/// Picks the format from the extension (.csv or .mat); anything else is an InputError.
void WriteResult(const SimulationResult& r, const std::string& path);

/// Reads a CSV written by WriteResultCsv (t, the 12 states, then u1..un; further columns are
/// ignored). Throws InputError naming the file and line on a malformed file.
SimulationResult ReadResultCsv(const std::string& path);

/// Columns of a result file after the commands (a closed-loop run's x_d ... psi_d).
struct ResultColumns {
  std::vector<std::string> names;  ///< header names (C)
  MatX values;                     ///< C x N
};
/// The same, also returning the further columns through `extra` (when not null), which must then
/// be numbers and finite too.
SimulationResult ReadResultCsv(const std::string& path, ResultColumns* extra);

/// Reads a MAT file as WriteResultMat writes it (t N x 1 or 1 x N, eout and bout N x 6, u N x n).
/// Throws InputError naming the file and the variable that is missing, mis-sized or non-finite.
SimulationResult ReadResultMat(const std::string& path);

}  // namespace rovbench
