// The closed-loop navigation sensors: rates, noise statistics, reproducibility, angle wrapping and
// the messages of a bad description.
#include "rovbench/navigation/sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

constexpr double kDt = 0.01;  // the book's 100 Hz sampling (Sect. 3.6.4), as the control period

Vec12 SomeState() {
  Vec12 x;
  x << 1.0, -2.0, 3.0, 0.1, -0.2, 0.3, 0.4, -0.05, 0.02, 0.01, -0.03, 0.2;
  return x;
}

// Every instrument at 100 Hz with distinct noise and bias, for the statistics.
NavigationSensors AllAt100Hz() {
  NavigationSensors s = NavigationSensors::Book();
  s.position_fix.enabled = true;
  for (auto* spec : {&s.dvl, &s.gyro, &s.attitude, &s.position_fix}) spec->rate_hz = 100.0;
  s.depth.rate_hz = 100.0;
  s.dvl.bias << 0.002, -0.001, 0.003;
  s.gyro.bias << 0.001, 0.0, -0.002;
  s.attitude.bias << 0.005, -0.005, 0.01;
  s.depth.bias << 0.01;
  s.position_fix.bias << 0.2, -0.1, 0.05;
  return s;
}

std::string MessageOf(const NavigationSensors& s, double dt = kDt) {
  try {
    ValidateNavigationSensors(s, dt, "observation.sensors");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NavigationSensors, BookDefaultsReuseTheIdentificationNoiseFigures) {
  const NavigationSensors s = NavigationSensors::Book();
  // Exact: the defaults are the identification module's NoisyBookSensors numbers, typed once here.
  EXPECT_EQ(s.dvl.noise_std, Vec3::Constant(0.005));
  EXPECT_EQ(s.gyro.noise_std, Vec3::Constant(0.002));
  EXPECT_EQ(s.attitude.noise_std, Vec3::Constant(0.003));
  EXPECT_EQ(s.depth.noise_std(0), 0.005);
  EXPECT_FALSE(s.position_fix.enabled);
  EXPECT_NO_THROW(ValidateNavigationSensors(s, kDt, "sensors"));
  const NavigationSensors z = NavigationSensors::NoiseFree();
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const auto which = static_cast<NavigationInstrument>(i);
    EXPECT_EQ(z.NoiseStd(which), Vec3::Zero());
    EXPECT_EQ(z.Bias(which), Vec3::Zero());
    EXPECT_EQ(z.RateHz(which), s.RateHz(which));
  }
}

TEST(NavigationSensors, EachInstrumentReadsAtItsOwnRate) {
  NavigationSensors s = NavigationSensors::Book();
  SensorSampler off(s, kDt, 1);
  s.position_fix.enabled = true;
  SensorSampler sampler(s, kDt, 1);
  EXPECT_EQ(sampler.Decimation(NavigationInstrument::kDvl), 20);  // 5 Hz at 100 Hz
  EXPECT_EQ(sampler.Decimation(NavigationInstrument::kDepth), 10);
  EXPECT_EQ(sampler.Decimation(NavigationInstrument::kPositionFix), 100);
  EXPECT_EQ(off.Decimation(NavigationInstrument::kPositionFix), 0);
  Measurements m, m_off;
  int counts[kNavigationInstrumentCount] = {};
  for (long k = 0; k < 1000; ++k) {
    sampler.Sample(k, SomeState(), &m);
    off.Sample(k, SomeState(), &m_off);
    EXPECT_EQ(m.sample, k);
    EXPECT_DOUBLE_EQ(m.time_s, k * kDt);
    EXPECT_EQ(m.has_dvl, k % 20 == 0);
    EXPECT_EQ(m.has_depth, k % 10 == 0);
    EXPECT_EQ(m.has_position_fix, k % 100 == 0);
    EXPECT_TRUE(m.has_gyro && m.has_attitude);
    EXPECT_FALSE(m_off.has_position_fix);  // disabled: never
    for (int i = 0; i < kNavigationInstrumentCount; ++i)
      counts[i] += m.Has(static_cast<NavigationInstrument>(i));
  }
  EXPECT_EQ(counts[0], 50);
  EXPECT_EQ(counts[1], 1000);
  EXPECT_EQ(counts[2], 1000);
  EXPECT_EQ(counts[3], 100);
  EXPECT_EQ(counts[4], 10);
}

TEST(NavigationSensors, NoiseAndBiasMatchTheSpecification) {
  const NavigationSensors s = AllAt100Hz();
  SensorSampler sampler(s, kDt, 20240611);
  const Vec12 x = SomeState();
  constexpr int kN = 20000;
  // Per channel (15): sum and sum of squares of y - h(x), and the first two channels' cross sum.
  Eigen::Matrix<double, 15, 1> sum = Eigen::Matrix<double, 15, 1>::Zero(), sq = sum;
  double cross01 = 0.0;
  Measurements m;
  for (long k = 0; k < kN; ++k) {
    sampler.Sample(k, x, &m);
    Eigen::Matrix<double, 15, 1> e;
    e << m.dvl - x.segment<3>(6), m.gyro - x.segment<3>(9), m.attitude - x.segment<3>(3), m.depth - x(2), 0.0,
        0.0, m.position_fix - x.head<3>();
    sum += e;
    sq += e.cwiseAbs2();
    cross01 += (e(0) - s.dvl.bias(0)) * (e(1) - s.dvl.bias(1));
  }
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const auto which = static_cast<NavigationInstrument>(i);
    for (int c = 0; c < kNavigationInstrumentSize[i]; ++c) {
      const int ch = 3 * i + c;
      const double sigma = s.NoiseStd(which)(c), bias = s.Bias(which)(c);
      const double mean = sum(ch) / kN;
      const double sd = std::sqrt(sq(ch) / kN - mean * mean);
      // 4 standard errors (sigma / sqrt(N) for the mean, sigma / sqrt(2N) for the std): a seeded draw
      // that a correct sampler would fail with probability 6e-5 per channel.
      EXPECT_NEAR(mean, bias, 4.0 * sigma / std::sqrt(kN)) << kNavigationInstrumentNames[i] << " " << c;
      EXPECT_NEAR(sd, sigma, 4.0 * sigma / std::sqrt(2.0 * kN)) << kNavigationInstrumentNames[i] << " " << c;
    }
  }
  // Components independent: the correlation's standard error is 1 / sqrt(N); 4 of them.
  const double rho = cross01 / kN / (s.dvl.noise_std(0) * s.dvl.noise_std(1));
  EXPECT_LT(std::abs(rho), 4.0 / std::sqrt(kN));
}

TEST(NavigationSensors, ASeedGivesTheSameDataAndInstrumentsHaveSeparateStreams) {
  NavigationSensors s = NavigationSensors::Book();
  SensorSampler a(s, kDt, 7), b(s, kDt, 7), c(s, kDt, 8);
  s.position_fix.enabled = true;  // an extra instrument must not change the others' noise
  s.depth.rate_hz = 50.0;         // nor a re-rated one
  SensorSampler d(s, kDt, 7);
  Measurements ma, mb, mc, md;
  int differ = 0;
  for (long k = 0; k < 200; ++k) {
    a.Sample(k, SomeState(), &ma);
    b.Sample(k, SomeState(), &mb);
    c.Sample(k, SomeState(), &mc);
    d.Sample(k, SomeState(), &md);
    // Exact: the same engine outputs through the same arithmetic.
    EXPECT_EQ(ma.gyro, mb.gyro);
    EXPECT_EQ(ma.attitude, mb.attitude);
    EXPECT_EQ(ma.gyro, md.gyro);
    EXPECT_EQ(ma.attitude, md.attitude);
    if (ma.has_dvl) {
      EXPECT_EQ(ma.dvl, mb.dvl);
      EXPECT_EQ(ma.dvl, md.dvl);
    }
    if (ma.has_depth) {
      EXPECT_EQ(ma.depth, mb.depth);
    }
    differ += (ma.gyro != mc.gyro);
  }
  EXPECT_EQ(differ, 200);  // another seed: every reading differs
}

TEST(NavigationSensors, HeadingAndRollAreWrappedIntoMinusPiPi) {
  constexpr double kPi = std::numbers::pi;
  NavigationSensors s = NavigationSensors::NoiseFree();
  SensorSampler exact(s, kDt, 1);
  Vec12 x = SomeState();
  Measurements m;
  x(5) = 7.0;
  exact.Sample(0, x, &m);
  EXPECT_NEAR(m.attitude(2), 7.0 - 2.0 * kPi, 1e-15);  // one rounding of 2 pi
  x(5) = -kPi;
  x(3) = 3.5;
  exact.Sample(1, x, &m);
  EXPECT_EQ(m.attitude(2), kPi);  // (-pi, pi]: -pi maps to +pi
  EXPECT_NEAR(m.attitude(0), 3.5 - 2.0 * kPi, 1e-15);
  // With noise around the seam, every heading lands in (-pi, pi], on both sides of it.
  s = NavigationSensors::Book();
  s.attitude.noise_std(2) = 0.05;
  SensorSampler noisy(s, kDt, 3);
  x(5) = kPi;
  int negative = 0;
  for (long k = 0; k < 1000; ++k) {
    noisy.Sample(k, x, &m);
    EXPECT_GT(m.attitude(2), -kPi);
    EXPECT_LE(m.attitude(2), kPi);
    negative += m.attitude(2) < 0.0;
  }
  EXPECT_GT(negative, 400);  // half of the draws cross the seam; binomial(1000, 0.5) > 400 w.p. 1 - 1e-9
  EXPECT_LT(negative, 600);
}

TEST(NavigationSensors, ValidationNamesTheKey) {
  NavigationSensors s = NavigationSensors::Book();
  s.dvl.rate_hz = -1.0;
  EXPECT_EQ(MessageOf(s), "observation.sensors.dvl.rate_hz: must be positive and finite, got -1 [Hz]");

  s = NavigationSensors::Book();
  s.dvl.rate_hz = 3.0;  // 0.333 s is no whole number of 0.01 s periods
  EXPECT_NE(MessageOf(s).find("observation.sensors.dvl.rate_hz: the period 1/rate_hz = 0.333"),
            std::string::npos)
      << MessageOf(s);
  EXPECT_NE(MessageOf(s).find("integer multiple"), std::string::npos);
  EXPECT_NE(MessageOf(s).find("controller instants"), std::string::npos);

  s = NavigationSensors::Book();
  s.gyro.rate_hz = 200.0;  // faster than the controller: half a period
  EXPECT_NE(MessageOf(s).find("observation.sensors.gyro.rate_hz: the period"), std::string::npos);

  s = NavigationSensors::Book();
  s.position_fix.rate_hz = 3.0;  // disabled: its rate need not fit the control period
  EXPECT_EQ(MessageOf(s), "");
  s.position_fix.enabled = true;
  EXPECT_NE(MessageOf(s).find("observation.sensors.position_fix.rate_hz"), std::string::npos);

  s = NavigationSensors::Book();
  s.depth.noise_std(0) = -0.1;
  EXPECT_EQ(MessageOf(s),
            "observation.sensors.depth.noise_std[0]: must be non-negative and finite, got -0.1 [m]");
  s = NavigationSensors::Book();
  s.gyro.bias(1) = std::nan("");
  EXPECT_EQ(MessageOf(s), "observation.sensors.gyro.bias[1]: must be finite, got nan [rad/s]");
  EXPECT_NE(MessageOf(NavigationSensors::Book(), 0.0).find("control_period_s"), std::string::npos);

  // 1 / rate_hz carries rounding: a 1/0.3 Hz DVL at 0.1 s (ratio 3 within a few ulp) is accepted.
  s = NavigationSensors::Book();
  s.gyro.rate_hz = s.attitude.rate_hz = 10.0;
  s.dvl.rate_hz = 1.0 / 0.3;
  EXPECT_EQ(MessageOf(s, 0.1), "");
  EXPECT_EQ(SensorSampler(s, 0.1, 1).Decimation(NavigationInstrument::kDvl), 3);
}

TEST(NavigationSensors, SamplesMustComeInOrder) {
  SensorSampler sampler(NavigationSensors::Book(), kDt, 1);
  Measurements m;
  sampler.Sample(3, SomeState(), &m);
  EXPECT_THROW(sampler.Sample(3, SomeState(), &m), std::invalid_argument);
  EXPECT_THROW(sampler.Sample(-1, SomeState(), &m), std::invalid_argument);
  EXPECT_NO_THROW(sampler.Sample(10, SomeState(), &m));  // skipping ahead is allowed
}

}  // namespace
}  // namespace rovbench
