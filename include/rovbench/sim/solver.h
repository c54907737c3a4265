// The choice of ODE solver and its settings, as scenario files, flags and the bindings name them.
// The solvers themselves are in sim/integrator.h.
#pragma once

#include <string>

namespace rovbench {

enum class SolverKind { Dopri5, Rk4 };

struct SolverOptions {
  SolverKind kind = SolverKind::Dopri5;  ///< adaptive Dormand-Prince 5(4), or fixed-step RK4
  double rtol = 1e-3;                    ///< Dopri5 relative tolerance (the book's ode45 setting)
  double atol = 1e-6;                    ///< Dopri5 absolute tolerance (ode45's default)
  double rk4_step_s = 0.01;              ///< RK4 step [s]; shortened to land exactly on samples
};

/// "dopri5" or "rk4".
const char* SolverName(SolverKind k);
/// The kind of a name SolverName gives; InputError "`what`: solver 'x' (expected dopri5 or rk4)".
SolverKind ParseSolverKind(const std::string& name, const std::string& what = "solver");

/// InputError "`what`.rtol: ..." (atol, step_s) for tolerances that are not positive and finite, or an RK4
/// step that is not (the step only when `check_rk4_step`: the closed loop derives its step from the period).
void ValidateSolverOptions(const SolverOptions& s, const std::string& what, bool check_rk4_step = true);

}  // namespace rovbench
