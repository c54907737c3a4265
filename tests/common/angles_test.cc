// The one angle-wrapping rule: (-pi, pi], identity inside, periodic outside.
#include "rovbench/common/angles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rovbench {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Angles, InsideIsUntouchedBitForBit) {
  for (double a : {0.0, -0.0, 1e-300, 3.0, -3.0, kPi, -kPi + 1e-15}) EXPECT_EQ(WrapAngle(a), a) << a;
}

TEST(Angles, TheHalfOpenInterval) {
  EXPECT_EQ(WrapAngle(-kPi), kPi);  // -pi is pi: the interval is (-pi, pi]
  EXPECT_EQ(WrapAngle(3.0 * kPi), kPi);
  EXPECT_EQ(WrapAngle(-3.0 * kPi), kPi);
}

TEST(Angles, OutsideFoldsByWholeTurns) {
  // 1e-12 rad: std::remainder is exact, the error is that of representing a + 2 pi k.
  for (double a = -50.0; a <= 50.0; a += 0.731) {
    const double w = WrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    const double turns = (a - w) / (2.0 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12) << a;
  }
}

}  // namespace
}  // namespace rovbench
