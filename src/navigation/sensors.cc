#include "rovbench/navigation/sensors.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "rovbench/common/angles.h"
#include "rovbench/common/errors.h"

namespace rovbench {
namespace {

constexpr const char* kUnits[kNavigationInstrumentCount] = {"m/s", "rad/s", "rad", "m", "m"};
constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;
// Periods within this relative distance of an integer number of control periods count as that
// integer: rate_hz = 1 / (n dt) computed in double is off by a few ulp, never by 1e-9.
constexpr double kPeriodTolerance = 1e-9;

template <int N>
Vec3 Pad(const Eigen::Matrix<double, N, 1>& v) {
  Vec3 out = Vec3::Zero();
  out.head<N>() = v;
  return out;
}

std::string Key(const std::string& source, int i, const char* field) {
  return fmt::format("{}{}{}.{}", source, source.empty() ? "" : ".", kNavigationInstrumentNames[i], field);
}

// Control periods per reading for a rate, or 0 when 1 / rate_hz is no integer multiple of dt.
long DecimationOf(double rate_hz, double dt) {
  const double ratio = 1.0 / (rate_hz * dt);
  const double n = std::round(ratio);
  if (n < 1.0 || std::abs(ratio - n) > kPeriodTolerance * ratio) return 0;
  return static_cast<long>(n);
}

}  // namespace

std::uint64_t SplitMix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

NavigationSensors NavigationSensors::Book() {
  NavigationSensors s;
  // DVL: bottom-track DVLs ping at 1-10 Hz (the velocity is an average over a ping); 5 Hz.
  s.dvl.rate_hz = 5.0;
  s.dvl.noise_std = Vec3::Constant(0.005);
  // IMU: rate gyro and attitude at the book's 100 Hz (Sect. 3.6.4).
  s.gyro.rate_hz = 100.0;
  s.gyro.noise_std = Vec3::Constant(0.002);
  s.attitude.rate_hz = 100.0;
  s.attitude.noise_std = Vec3::Constant(0.003);
  // Pressure depth: oversampling pressure sensors convert in tens of ms; 10 Hz.
  s.depth.rate_hz = 10.0;
  s.depth.noise_std(0) = 0.005;
  // USBL: one fix per acoustic round trip, ~1 Hz; 0.1 m is ~1 % of a 10 m slant range.
  s.position_fix.enabled = false;
  s.position_fix.rate_hz = 1.0;
  s.position_fix.noise_std = Vec3::Constant(0.1);
  return s;
}

NavigationSensors NavigationSensors::NoiseFree() {
  NavigationSensors s = Book();
  s.dvl.noise_std.setZero();
  s.gyro.noise_std.setZero();
  s.attitude.noise_std.setZero();
  s.depth.noise_std.setZero();
  s.position_fix.noise_std.setZero();
  return s;
}

namespace {

// Calls fn with the instrument's spec; fn returns the same type for NavigationSensorSpec<3> and <1>.
template <typename Fn>
auto Visit(const NavigationSensors& s, NavigationInstrument i, Fn&& fn) {
  switch (i) {
    case NavigationInstrument::kDvl:
      return fn(s.dvl);
    case NavigationInstrument::kGyro:
      return fn(s.gyro);
    case NavigationInstrument::kAttitude:
      return fn(s.attitude);
    case NavigationInstrument::kDepth:
      return fn(s.depth);
    case NavigationInstrument::kPositionFix:
      return fn(s.position_fix);
  }
  throw std::logic_error("navigation: bad instrument");
}

}  // namespace

bool NavigationSensors::Enabled(NavigationInstrument i) const {
  return Visit(*this, i, [](const auto& s) { return s.enabled; });
}
double NavigationSensors::RateHz(NavigationInstrument i) const {
  return Visit(*this, i, [](const auto& s) { return s.rate_hz; });
}
Vec3 NavigationSensors::NoiseStd(NavigationInstrument i) const {
  return Visit(*this, i, [](const auto& s) { return Pad(s.noise_std); });
}
Vec3 NavigationSensors::Bias(NavigationInstrument i) const {
  return Visit(*this, i, [](const auto& s) { return Pad(s.bias); });
}

bool Measurements::Has(NavigationInstrument i) const {
  switch (i) {
    case NavigationInstrument::kDvl:
      return has_dvl;
    case NavigationInstrument::kGyro:
      return has_gyro;
    case NavigationInstrument::kAttitude:
      return has_attitude;
    case NavigationInstrument::kDepth:
      return has_depth;
    case NavigationInstrument::kPositionFix:
      return has_position_fix;
  }
  throw std::logic_error("navigation: bad instrument");
}

Vec3 Measurements::Value(NavigationInstrument i) const {
  switch (i) {
    case NavigationInstrument::kDvl:
      return dvl;
    case NavigationInstrument::kGyro:
      return gyro;
    case NavigationInstrument::kAttitude:
      return attitude;
    case NavigationInstrument::kDepth:
      return Vec3(depth, 0.0, 0.0);
    case NavigationInstrument::kPositionFix:
      return position_fix;
  }
  throw std::logic_error("navigation: bad instrument");
}

void ValidateNavigationSensors(const NavigationSensors& sensors, double control_period_s,
                               const std::string& source) {
  if (!std::isfinite(control_period_s) || control_period_s <= 0.0) {
    throw InputError(fmt::format("{}{}control_period_s: must be positive and finite, got {} [s]", source,
                                 source.empty() ? "" : ": ", control_period_s));
  }
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const auto which = static_cast<NavigationInstrument>(i);
    const double rate = sensors.RateHz(which);
    if (!std::isfinite(rate) || rate <= 0.0) {
      throw InputError(
          fmt::format("{}: must be positive and finite, got {} [Hz]", Key(source, i, "rate_hz"), rate));
    }
    const Vec3 std = sensors.NoiseStd(which), bias = sensors.Bias(which);
    for (int c = 0; c < kNavigationInstrumentSize[i]; ++c) {
      if (!std::isfinite(std(c)) || std(c) < 0.0) {
        throw InputError(fmt::format("{}[{}]: must be non-negative and finite, got {} [{}]",
                                     Key(source, i, "noise_std"), c, std(c), kUnits[i]));
      }
      if (!std::isfinite(bias(c))) {
        throw InputError(fmt::format("{}[{}]: must be finite, got {} [{}]", Key(source, i, "bias"), c,
                                     bias(c), kUnits[i]));
      }
    }
    if (sensors.Enabled(which) && DecimationOf(rate, control_period_s) == 0) {
      throw InputError(fmt::format(
          "{}: the period 1/rate_hz = {} s must be an integer multiple (>= 1) of the control period {} s "
          "(within {} relative), so that readings land on controller instants; got {} [Hz]",
          Key(source, i, "rate_hz"), 1.0 / rate, control_period_s, kPeriodTolerance, rate));
    }
  }
}

SensorSampler::SensorSampler(const NavigationSensors& sensors, double control_period_s, std::uint64_t seed,
                             const std::string& source)
    : sensors_(sensors),
      control_period_s_(control_period_s),
      rng_{NormalGenerator(SplitMix64(seed + 1 * kGoldenGamma)),
           NormalGenerator(SplitMix64(seed + 2 * kGoldenGamma)),
           NormalGenerator(SplitMix64(seed + 3 * kGoldenGamma)),
           NormalGenerator(SplitMix64(seed + 4 * kGoldenGamma)),
           NormalGenerator(SplitMix64(seed + 5 * kGoldenGamma))} {
  ValidateNavigationSensors(sensors, control_period_s, source);
  for (int i = 0; i < kNavigationInstrumentCount; ++i) {
    const auto which = static_cast<NavigationInstrument>(i);
    decimation_[i] = sensors.Enabled(which) ? DecimationOf(sensors.RateHz(which), control_period_s) : 0;
  }
}

void SensorSampler::Sample(long k, const Vec12& true_state, Measurements* out) {
  if (k < 0 || k <= last_k_) {
    throw std::invalid_argument(
        fmt::format("SensorSampler::Sample: k must be >= 0 and increase, got {} after {}", k, last_k_));
  }
  last_k_ = k;
  out->sample = k;
  out->time_s = static_cast<double>(k) * control_period_s_;
  // One reading: truth + bias + std .* n, the draws in component order.
  auto read = [&](int i, const auto& spec, auto first_state, auto* value) {
    constexpr int n = std::decay_t<decltype(spec.noise_std)>::RowsAtCompileTime;
    for (int c = 0; c < n; ++c) {
      const double noise = rng_[i]();  // drawn even when noise_std is 0: the stream never depends on it
      (*value)(c) = true_state(first_state + c) + spec.bias(c) + spec.noise_std(c) * noise;
    }
  };
  auto due = [&](int i) { return decimation_[i] > 0 && k % decimation_[i] == 0; };
  out->has_dvl = due(0);
  if (out->has_dvl) read(0, sensors_.dvl, 6, &out->dvl);
  out->has_gyro = due(1);
  if (out->has_gyro) read(1, sensors_.gyro, 9, &out->gyro);
  out->has_attitude = due(2);
  if (out->has_attitude) {
    read(2, sensors_.attitude, 3, &out->attitude);
    // An AHRS reports roll and heading in (-pi, pi]; pitch lies in [-pi/2, pi/2] by the zyx convention.
    out->attitude(0) = WrapAngle(out->attitude(0));
    out->attitude(2) = WrapAngle(out->attitude(2));
  }
  out->has_depth = due(3);
  if (out->has_depth) {
    Eigen::Matrix<double, 1, 1> z;
    read(3, sensors_.depth, 2, &z);
    out->depth = z(0);
  }
  out->has_position_fix = due(4);
  if (out->has_position_fix) read(4, sensors_.position_fix, 0, &out->position_fix);
}

}  // namespace rovbench
