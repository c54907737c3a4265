// Uncertainty files (YAML) for Monte Carlo studies (`rovbench montecarlo --uncertainty`): one entry per
// uncertain parameter or group, each a distribution. Format: docs/montecarlo.md; example:
// examples/montecarlo/uncertainty.yaml.
//
//   added_mass: {relative_uniform: 0.3}          # every nonzero diagonal entry, +-30 %
//   quadratic_damping.r: {relative_normal: 0.1}  # overrides its group's entry
//   current.speed_m_s: {absolute_truncated_normal: 0.05, truncate_sigmas: 2, centre: 0.2}
//   current.direction_rad: {absolute_uniform: 3.141592653589793}
//   initial_state.psi: {absolute_uniform: 0.2}
#pragma once

#include <string>

#include "rovbench/study/uncertainty.h"

namespace rovbench {

/// Parses an uncertainty description. Each entry is a map with exactly one of relative_uniform,
/// absolute_uniform, relative_normal, absolute_normal, relative_truncated_normal,
/// absolute_truncated_normal (the spread), and optionally truncate_sigmas (truncated normals only,
/// default 2) and centre (individual parameters only). Errors are InputError
/// "source:line: key: message"; each entry keeps "source:line" (UncertainParameter::where), so that the
/// checks against the vehicle in ResolveUncertainty name the line too.
UncertaintySpec UncertaintyFromYaml(const std::string& text, const std::string& source = "<string>");
UncertaintySpec LoadUncertainty(const std::string& path);

}  // namespace rovbench
