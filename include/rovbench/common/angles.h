// Angle wrapping, the one rule used wherever an angle or an angle error is folded.
#pragma once

#include <cmath>
#include <numbers>

namespace rovbench {

/// a folded into (-pi, pi] [rad]. Angles are almost always inside already: std::remainder costs
/// ~20 ns, the test ~1, so it is only called outside.
inline double WrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  if (a > -kPi && a <= kPi) return a;
  const double w = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return w <= -kPi ? w + 2.0 * kPi : w;
}

}  // namespace rovbench
