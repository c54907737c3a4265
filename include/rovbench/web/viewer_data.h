// What the browser viewer is sent: a run to replay and the vehicle to draw, as JSON.
//
// Frames and units throughout: earth frame NED (x north, y east, z down) for positions [m] and
// Euler angles phi, theta, psi [rad] (ZYX, Eq. 1.5); body frame (x forward, y starboard, z down)
// for velocities [m/s, rad/s] and the vehicle's geometry [m]; commands in V, thrust in N.
// The page's side of this format is in docs/viewer.md.
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/vehicle.h"

namespace rovbench::web {

/// A run to replay, from any result file the CLI writes.
struct ViewerRun {
  std::string source;         ///< the file it came from
  std::string kind;           ///< "open-loop", "closed-loop" (has a reference) or "experiment"
  VecX t;                     ///< sample times [s] (N)
  MatX states;                ///< 12 x N: [eta; nu]
  MatX commands;              ///< n x N thruster commands [V]
  MatX reference;             ///< 6 x N eta_d(t) of a closed-loop run; empty otherwise
  std::vector<Vec6> targets;  ///< set-points and waypoints to mark
  /// n x N each thruster's actual thrust [N] (after lag and faults), from a CSV's `F1_N..Fn_N`;
  /// empty when the file has none (the thrust is then f_T times the command).
  MatX thrust;
  /// 3K x N the tether's node positions [m, NED], rows (x, y, z) of node 1 (at the anchor) to K
  /// (next to the vehicle), from a CSV's `tetherK_x ...` columns; empty when the run has no tether.
  MatX tether;
};

/// Reads `path`:
/// - a result CSV (`t,x,...,r,u1..un[,x_d..psi_d]`, what simulate, control and compare write),
///   with its optional columns found by name in any order after the commands: the reference
///   `x_d..psi_d`, the actual thrust `F1_N..Fn_N` (all n or none) and the tether's nodes
///   `tetherK_x, _y, _z[, _vx, _vy, _vz]` (complete groups for K = 1..K, velocities for all or none);
///   other columns (`thrustI_N`, `nI_rad_s`) are ignored;
/// - a result MAT file (t, eout, bout, u as simulate writes them);
/// - an identification record (`t_s,...`, what experiment writes): the pose and velocity channels
///   it has (x_m ... r_rad_s) are shown and the others are zero.
/// Throws InputError naming the file and line (or variable) when it is none of these or malformed,
/// and the column when the thrust or tether columns are incomplete, repeated or misnumbered.
ViewerRun LoadViewerRun(const std::string& path);

/// The poses where a reference trajectory (6 x N) stands still (equal, to round-off, on two
/// consecutive samples), in order, each listed once per visit: the set-point, or the start and the
/// waypoints of a path that holds at them.
std::vector<Vec6> RestingPoses(const MatX& reference);

/// The run as the page's /api/result JSON; thrust is `run.thrust` when the file had it, else
/// f_T * command for `vehicle`'s gain; a run with a tether adds `tether`, per sample the K node
/// positions ([N][K][3], NED m). Numbers are printed to 7 significant digits (the page draws in
/// float32).
std::string ViewerRunJson(const ViewerRun& run, const Vehicle& vehicle);

/// Where each thruster sits and pushes, for drawing (body frame, m): the direction is column i of
/// T's force rows, normalised; the position is the point of its line of action nearest the body
/// origin, d x m / |d|^2 from the moment rows m. T holds only forces and moments, so this is the
/// most any T says about where a thruster is; Eq. 3.8 is not the moment of a force at a point for
/// every column (m . d != 0), so the drawing shows the lines of action, not the real mounts.
struct ThrusterGlyph {
  Vec3 position_m;
  Vec3 direction;
  double max_thrust_N = 0.0;  ///< f_T times the larger command limit in magnitude
};
std::vector<ThrusterGlyph> ThrusterGlyphs(const Vehicle& vehicle);

/// The page's /api/vehicle JSON: name, thruster glyphs, the frame's box (the glyphs and r_B
/// enclosed with 0.1 m to spare, at least 0.8 x 0.6 x 0.5 m), r_B and r_G.
std::string VehicleJson(const Vehicle& vehicle);

}  // namespace rovbench::web
