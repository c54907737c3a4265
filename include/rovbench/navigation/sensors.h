// Closed-loop navigation sensors: what a controller can measure of the vehicle while it runs.
//
// Five instruments sample the true state x = [eta; nu] (rovbench/model/types.h: eta = [x y z phi
// theta psi] in NED [m, rad], nu = [u v w p q r] in the body frame [m/s, rad/s]) at their own
// rates, each an integer divisor of the control rate so that every reading lands on a controller
// instant k * control_period_s:
//
//   instrument    measures          unit    default rate   default noise std
//   dvl           u v w (body)      m/s     5 Hz           0.005
//   gyro          p q r (body)      rad/s   100 Hz         0.002
//   attitude      phi theta psi     rad     100 Hz         0.003   (AHRS; phi, psi in (-pi, pi])
//   depth         z (NED)           m       10 Hz          0.005
//   position_fix  x y z (NED)       m       1 Hz           0.1     (USBL; disabled by default)
//
// The Chapter 3 instruments (DVL, IMU, depth sensor) are those of the book's tank tests, sampled
// there at 100 Hz (Sect. 3.6.4); their noise figures are the identification module's
// NoisyBookSensors (rovbench/identification/experiments.h), since the book gives no data sheet.
// The rates and the position fix are this module's choice; docs/navigation.md justifies them.
//
// Each reading is  y = h(x) + bias + noise_std .* n,  n ~ N(0, I) white, independent across
// components, instruments and samples (the linear measurement model of Fossen 2011 Sect. 11.3, with a
// constant bias that the 12-state filter of ekf.h does not estimate).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rovbench/common/random.h"
#include "rovbench/model/types.h"

namespace rovbench {

/// The instruments, in the order the sampler draws and the filter updates.
enum class NavigationInstrument : int { kDvl = 0, kGyro, kAttitude, kDepth, kPositionFix };
inline constexpr int kNavigationInstrumentCount = 5;
/// Instrument names as a configuration file spells them (the keys of ValidateNavigationSensors).
inline constexpr const char* kNavigationInstrumentNames[kNavigationInstrumentCount] = {
    "dvl", "gyro", "attitude", "depth", "position_fix"};
/// Number of components each instrument measures.
inline constexpr int kNavigationInstrumentSize[kNavigationInstrumentCount] = {3, 3, 3, 1, 3};
/// The state index (into x = [eta; nu]) of each component: every instrument measures states
/// directly, so its measurement matrix H is a selection of rows of the 12x12 identity.
inline constexpr int kNavigationInstrumentStates[kNavigationInstrumentCount][3] = {
    {6, 7, 8}, {9, 10, 11}, {3, 4, 5}, {2, -1, -1}, {0, 1, 2}};

/// One instrument with N components (units as in the table above).
template <int N>
struct NavigationSensorSpec {
  using Vec = Eigen::Matrix<double, N, 1>;
  bool enabled = true;
  double rate_hz = 100.0;       ///< readings per second [Hz]; 1 / rate_hz a multiple of the control period
  Vec noise_std = Vec::Zero();  ///< standard deviation of the white noise, per component (>= 0)
  Vec bias = Vec::Zero();       ///< constant offset, per component
};

/// The navigation instrument suite of one vehicle.
struct NavigationSensors {
  NavigationSensorSpec<3> dvl;           ///< u v w [m/s], bottom-track body velocity
  NavigationSensorSpec<3> gyro;          ///< p q r [rad/s], IMU angular rate
  NavigationSensorSpec<3> attitude;      ///< phi theta psi [rad], IMU/AHRS attitude
  NavigationSensorSpec<1> depth;         ///< z [m], pressure depth of the body origin
  NavigationSensorSpec<3> position_fix;  ///< x y z [m], acoustic (USBL) position in NED

  /// The defaults of the table above: the identification module's NoisyBookSensors noise
  /// figures (u v w 0.005 m/s, p q r 0.002 rad/s, attitude 0.003 rad, z 0.005 m), no bias,
  /// and the position fix (0.1 m, 1 Hz) disabled.
  static NavigationSensors Book();
  /// Book() with every noise and bias zero (rates and enabled flags unchanged).
  static NavigationSensors NoiseFree();

  /// Rate, noise and bias of instrument i as N-vectors padded to 3 (depth uses entry 0).
  bool Enabled(NavigationInstrument i) const;
  double RateHz(NavigationInstrument i) const;
  Vec3 NoiseStd(NavigationInstrument i) const;
  Vec3 Bias(NavigationInstrument i) const;
};

/// Throws InputError when a description is unusable, naming the key as a configuration file
/// spells it below `source`, e.g. "observation.sensors.dvl.rate_hz: must be positive and finite, got -1
/// [Hz]":
/// a rate that is not positive and finite, a noise_std[i] that is negative or not finite, a
/// bias[i] that is not finite (for every instrument), and, for an enabled one, a period
/// 1 / rate_hz that is not an integer multiple (>= 1) of control_period_s within 1e-9 relative,
/// so that its readings land on controller instants. control_period_s must be positive [s].
void ValidateNavigationSensors(const NavigationSensors& sensors, double control_period_s,
                               const std::string& source);

/// What the sensors produced at one control sample: a flag and a value per instrument. Fixed
/// size, so that sampling allocates nothing. Values are meaningful only where the flag is set.
struct Measurements {
  long sample = -1;     ///< control sample index k
  double time_s = 0.0;  ///< k * control_period_s [s]
  bool has_dvl = false, has_gyro = false, has_attitude = false, has_depth = false, has_position_fix = false;
  Vec3 dvl = Vec3::Zero();           ///< u v w [m/s]
  Vec3 gyro = Vec3::Zero();          ///< p q r [rad/s]
  Vec3 attitude = Vec3::Zero();      ///< phi theta psi [rad], phi and psi in (-pi, pi]
  double depth = 0.0;                ///< z [m]
  Vec3 position_fix = Vec3::Zero();  ///< x y z [m]

  /// Whether instrument i produced a reading, and its value padded to 3 (depth in entry 0).
  bool Has(NavigationInstrument i) const;
  Vec3 Value(NavigationInstrument i) const;
  bool Any() const { return has_dvl || has_gyro || has_attitude || has_depth || has_position_fix; }
};

/// Samples the true state at control instants. An enabled instrument with period n control
/// periods (n = control_period_s^-1 / rate_hz, an integer) reads at every sample k with
/// k % n == 0, so k = 0 gives a reading from every enabled instrument.
///
/// Reproducibility: each instrument draws from its own NormalGenerator (common/random.h) seeded
/// with SplitMix64(seed + (i + 1) * 0x9E3779B97F4A7C15) for instrument index i, one N(0, 1) per
/// component in component order, only at the samples where it reads. So a seed gives the same
/// data on every platform, and enabling, disabling or re-rating one instrument leaves the noise of
/// the others unchanged.
class SensorSampler {
 public:
  /// Validates `sensors` against the control period (ValidateNavigationSensors with `source`).
  SensorSampler(const NavigationSensors& sensors, double control_period_s, std::uint64_t seed,
                const std::string& source = "sensors");

  /// Fills *out with the readings due at control sample k (>= 0) of `true_state` (12, x = [eta;
  /// nu] at t = k * control_period_s). Calls must come with strictly increasing k (the noise
  /// streams advance per reading); std::invalid_argument otherwise. Allocates nothing.
  void Sample(long k, const Vec12& true_state, Measurements* out);

  const NavigationSensors& sensors() const { return sensors_; }
  double control_period_s() const { return control_period_s_; }
  /// Control periods between two readings of instrument i (0 when disabled).
  long Decimation(NavigationInstrument i) const { return decimation_[static_cast<int>(i)]; }

 private:
  NavigationSensors sensors_;
  double control_period_s_;
  std::array<long, kNavigationInstrumentCount> decimation_{};
  std::array<NormalGenerator, kNavigationInstrumentCount> rng_;
  long last_k_ = -1;
};

/// The SplitMix64 finaliser (Steele, Lea and Flood 2014) used to derive the instruments' seeds.
std::uint64_t SplitMix64(std::uint64_t z);

}  // namespace rovbench
