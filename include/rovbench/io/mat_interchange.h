// MATLAB interchange: linear models and vehicles as MAT files (level 5, zlib-compressed, matio), so
// that a model goes into MATLAB as `ss(A, B, C, D)` and a parameter file like the book's
// `rovmodel75kg.mat` (loaded by its scripts, e.g. Sect. 4.1: `ML = M - Ma`, `-zb*W`) comes in as a
// Vehicle. Result files (t, eout, bout, u) are in rovbench/io/results.h. Format: docs/file-formats.md.
//
// Writes are atomic (rovbench/io/atomic_file.h): the file appears whole or not at all. Reads are
// tolerant of what MATLAB users do: variables the reader does not know are ignored, any real
// numeric class (double, single, integers) is accepted, a vector may be a row or a column, and a
// 6-element vector is accepted where a diagonal 6x6 matrix is meant. Every error is an InputError
// "FILE: VARIABLE: what is wrong".
#pragma once

#include <string>

#include "rovbench/analysis/state_space.h"
#include "rovbench/model/vehicle.h"

namespace rovbench {

/// True when `path` ends in ".mat" (any case): the extension LoadVehicle and the CLI dispatch on.
bool HasMatExtension(const std::string& path);

// ---- Linear models ------------------------------------------------------------------------------
//
// Variables, as MATLAB's ss object names its properties:
//   A (n x n), B (n x m), C (p x n), D (p x m)   real doubles
//   Ts (1 x 1)                                   sample time [s]: 0 continuous, > 0 discrete
//   StateName (n x 1), InputName (m x 1), OutputName (p x 1)   cell arrays of char row vectors
// so that in MATLAB `s = load('lin.mat'); sys = ss(s.A, s.B, s.C, s.D, s.Ts, 'StateName',
// s.StateName, 'InputName', s.InputName, 'OutputName', s.OutputName)`.

/// Writes `ss` (validated first: ValidateStateSpace names `path`). InputError when the file cannot
/// be written.
void WriteStateSpaceMat(const StateSpace& ss, const std::string& path);

/// Reads A, B, C, D (required) and Ts and the three name lists (optional: Ts = 0, names x1..xn,
/// u1..um, y1..yp). InputError naming the file and the variable when one is missing, not real
/// numeric, of inconsistent size or non-finite, when a name list is not a cell array of char rows
/// of the right length, or when Ts < 0 (MATLAB's -1, "unspecified", has no meaning here).
StateSpace ReadStateSpaceMat(const std::string& path);

// ---- Vehicles -----------------------------------------------------------------------------------
//
// Variables in the names of the book's scripts and Simulink blocks (Sects. 2.1-2.6, 4.1), SI units,
// matrices ordered [u v w p q r]:
//   m (1 x 1)    rigid-body mass [kg]; the scripts read m(1), and so does the reader
//   W, B (1 x 1) weight and buoyancy [N]
//   g (1 x 1)    gravity [m/s^2]
//   rg, rb (3 x 1)  centres of gravity and buoyancy in body axes [m] (Eq. 2.9's x_G ... z_B)
//   zb (1 x 1)   rb(3) again, the name the restoring terms of the scripts use (-zb*W)
//   I (3 x 3)    inertia tensor about the body origin as it stands in M_RB: [[Ix, -Ixy, -Ixz], ...]
//   Ix, Iy, Iz (1 x 1)  its diagonal [kg m^2] (Table 3.11)
//   M (6 x 6)    rigid-body mass matrix M_RB of Eq. 1.3 / Eq. 2.3
//   Ma (6 x 6)   the added-mass derivatives [X_udot X_vdot ...; ...] of Eq. 2.4 with their sign:
//                Ma = -M_A, negative diagonal, so that the scripts' ML = M - Ma = M_RB + M_A
//                and Xudot = Ma(1,1) hold
//   DL, DQ (6 x 6)  linear and quadratic damping D_L = -diag(X_u, ...), D_Q (Eqs. 2.8a-b), positive
//   T (6 x n)    thruster configuration matrix, tau = T u (Eq. 2.14, Eq. 3.8)
//   fT (1 x 1)   thrust per command volt f_T [N/V] (Sect. 1.3)
//   umin, umax (n x 1)  command limits [V] (the saturation block of Sect. 3.7)
//   name (char)  the vehicle's name
// A vehicle written here reads back bit for bit.

/// Writes every variable above. The vehicle is validated first (ValidateVehicle naming `path`).
void WriteVehicleMat(const Vehicle& v, const std::string& path);

/// Reads a vehicle, tolerating a file that has only the book's variables:
///   required  Ma, DL, DQ, T, W, B; rb or zb (then rb = [xb; yb; zb], xb and yb 0 if absent);
///             m or M (the mass); I, or Ix, Iy and Iz (no products of inertia), or M (the inertia)
///   optional  rg (default: from M when present, else 0: the book's origin is the CG, Table 3.11),
///             g (9.81, Table 3.11), fT (1 N/V, Sect. 1.3), umin/umax (-100/+100 V each, Sect. 3.7;
///             a scalar applies to every thruster), name (the file's stem)
/// Where variables say the same thing twice (m and M(1,1); I, Ix..Iz and M(4:6,4:6); rg and M;
/// zb and rb(3)), they must agree to 1e-9 relative, else an InputError names both. A positive
/// diagonal entry of Ma is rejected with the sign convention spelled out (it would be an added mass
/// stored as M_A instead of -M_A). The result is validated (ValidateVehicle) with the messages in
/// terms of the MAT variables. InputError "FILE: VARIABLE: message" for every problem.
Vehicle ReadVehicleMat(const std::string& path);

}  // namespace rovbench
