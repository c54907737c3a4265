// Free-decay identification by output-error fitting (Sects. 3.2-3.3, Eqs. 3.4-3.5).
#include "rovbench/identification/free_decay.h"

#include <gtest/gtest.h>

#include <random>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

// The benchmark's surge values on a spring rig: m = 75 kg, m_a = 20.4 kg (X_udot), D_L = 3.22 N s/m,
// D_Q = 105.29 N s^2/m^2 (Fig. 3.9), k = 200 N/m (a 0.23 Hz oscillation), released from 0.3 m.
constexpr double kMa = 20.4, kDl = 3.221, kDq = 105.29;
const FreeDecayRig kRig{75.0, 200.0};

FreeDecayGuess RoughGuess() {
  FreeDecayGuess g;
  g.added_mass = 5.0;  // a quarter of the truth
  g.linear_damping = 1.0;
  g.quadratic_damping = 10.0;
  return g;
}

TEST(FreeDecay, NoiseFreeDataGiveTheTrueParameters) {
  const VecX t = VecX::LinSpaced(3001, 0.0, 30.0);
  const VecX x = SimulateFreeDecay(t, kRig, kMa, kDl, kDq, 0.3, 0.0);
  const FreeDecayEstimate e = FitFreeDecay(t, x, kRig, RoughGuess());
  // The data are the model's own output: the minimum is exact, so only the stopping tolerance of
  // Levenberg-Marquardt (relative 1e-12 in the parameters) separates the estimate from the truth.
  EXPECT_NEAR(e.added_mass, kMa, 1e-6 * kMa);
  EXPECT_NEAR(e.linear_damping, kDl, 1e-6 * kDl);
  EXPECT_NEAR(e.quadratic_damping, kDq, 1e-6 * kDq);
  EXPECT_NEAR(e.x0, 0.3, 1e-9);
  EXPECT_LT(e.rms_residual, 1e-10);
  EXPECT_NE(e.status.find("converged"), std::string::npos) << e.status;
}

TEST(FreeDecay, NoisyDisplacementsBracketTheTruthInThreeSigma) {
  // Gaussian noise of 2 mm on the measured displacement (output noise only, so least squares is
  // unbiased and sigma^2 (J'J)^-1 is its covariance to first order): in at least 95 % of 200 seeded
  // trials each true value lies within 3 standard deviations (expected 99.7 %).
  const VecX t = VecX::LinSpaced(251, 0.0, 10.0);  // 25 Hz: two periods of the 4.3 s oscillation
  const VecX clean = SimulateFreeDecay(t, kRig, kMa, kDl, kDq, 0.3, 0.0);
  std::mt19937_64 rng(20261213);
  std::normal_distribution<double> noise(0.0, 0.002);
  int inside[3] = {0, 0, 0};
  constexpr int kTrials = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    VecX x = clean;
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += noise(rng);
    const FreeDecayEstimate e = FitFreeDecay(t, x, kRig, RoughGuess());
    inside[0] += std::abs(e.added_mass - kMa) <= 3 * e.added_mass_std;
    inside[1] += std::abs(e.linear_damping - kDl) <= 3 * e.linear_damping_std;
    inside[2] += std::abs(e.quadratic_damping - kDq) <= 3 * e.quadratic_damping_std;
  }
  for (int i = 0; i < 3; ++i) EXPECT_GE(inside[i], 190) << "parameter " << i;
}

TEST(FreeDecay, WithoutASpringTheAddedMassIsHeldAndTheDampingFitted) {
  // k = 0: a pure velocity decay fixes D / (m + m_a) only, so the added mass is taken as known.
  FreeDecayRig rig{75.0, 0.0};
  const VecX t = VecX::LinSpaced(1001, 0.0, 20.0);
  const VecX x = SimulateFreeDecay(t, rig, kMa, kDl, kDq, 0.0, 0.5);
  FreeDecayGuess g = RoughGuess();
  g.added_mass = kMa;
  const FreeDecayEstimate e = FitFreeDecay(t, x, rig, g);
  EXPECT_EQ(e.added_mass, kMa);
  EXPECT_EQ(e.added_mass_std, 0.0);
  EXPECT_NEAR(e.linear_damping, kDl, 1e-5 * kDl);
  EXPECT_NEAR(e.quadratic_damping, kDq, 1e-5 * kDq);
}

TEST(FreeDecay, BadDataAreInputErrors) {
  const VecX t = VecX::LinSpaced(20, 0.0, 1.0);
  VecX x = VecX::Zero(20);
  EXPECT_THROW(FitFreeDecay(t, VecX::Zero(19), kRig, RoughGuess()), InputError);
  EXPECT_THROW(FitFreeDecay(t.head(5), x.head(5), kRig, RoughGuess()), InputError);
  x(7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(FitFreeDecay(t, x, kRig, RoughGuess()), InputError);
  VecX tb = t;
  tb(4) = tb(3);
  EXPECT_THROW(FitFreeDecay(tb, VecX::Zero(20), kRig, RoughGuess()), InputError);
  EXPECT_THROW(FitFreeDecay(t, VecX::Zero(20), FreeDecayRig{0.0, 1.0}, RoughGuess()), InputError);
}

}  // namespace
}  // namespace rovbench
