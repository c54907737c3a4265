// Identification experiments on a simulated vehicle and the measurement record they produce.
//
// The book's tank tests (Sect. 3.6.4): sensors sampled at 100 Hz (DVL, IMU, depth sensor); a heave
// step with T3 = T4 giving about 10 N to 1 m depth (Sect. 3.6.4.1); constant yaw commands of
// 1.3-2.7 V on T1, T2, T5, T6 run to a steady yaw rate (Fig. 3.22) and +-2.7 V / +-2.9 V sine
// commands (Figs. 3.24-3.27) (Sect. 3.6.4.2); and the free-decay tests of Sects. 3.2-3.3. Each
// experiment simulates any vehicle Model open loop and samples the run with a SensorSuite whose noise
// comes from one std::mt19937_64 the caller seeds: the same seed gives identical data.
//
// Frames and units follow rovbench/model/types.h: eta = [x y z phi theta psi] in NED [m, rad],
// nu = [u v w p q r] in the body frame [m/s, rad/s]; commands in V.
#pragma once

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rovbench/model/dynamics.h"
#include "rovbench/model/types.h"
#include "rovbench/sim/scenario.h"
#include "rovbench/sim/simulator.h"

namespace rovbench {

// ---------------------------------------------------------------------------------------------
// The measurement record

/// Sampled data of one experiment, as a CSV file holds it (rovbench/io/identification_data.h).
/// Channel names match [A-Za-z][A-Za-z0-9]* and are neither "t" nor u<digits> (the command
/// columns); units are spelled as in the CSV header (KnownUnits(): "m_s" for m/s, ...).
struct IdentificationData {
  std::string source;                 ///< where the record came from (experiment or file), for messages
  VecX t;                             ///< sample times [s] (N), strictly increasing
  MatX commands;                      ///< n x N thruster commands [V] as applied (saturated)
  std::vector<std::string> channels;  ///< channel names, e.g. "w" (C)
  std::vector<std::string> units;     ///< unit of each channel, e.g. "m_s" (C)
  MatX values;                        ///< C x N: row c is channel c in units[c]

  int samples() const { return static_cast<int>(t.size()); }
  int thruster_count() const { return static_cast<int>(commands.rows()); }
  int channel_count() const { return static_cast<int>(channels.size()); }
  bool HasChannel(const std::string& name) const;
  /// Row of `name` in values; throws InputError naming `source`, the channel and those present.
  int ChannelIndex(const std::string& name) const;
  /// The samples of channel `name` (N); throws InputError like ChannelIndex.
  VecX Channel(const std::string& name) const;
  /// The unit of channel `name`; throws InputError like ChannelIndex.
  const std::string& Unit(const std::string& name) const;
};

/// The units a channel may carry, in header spelling: s, m, m_s, m_s2, rad, rad_s, rad_s2, N, N_m, V.
const std::vector<std::string>& KnownUnits();

/// Throws InputError naming `source` when the record is inconsistent: sizes, N = 0, a non-finite
/// value, times not strictly increasing, a bad or duplicate channel name, an unknown unit.
void ValidateIdentificationData(const IdentificationData& d, const std::string& source);

// ---------------------------------------------------------------------------------------------
// Sensors

// clang-format off
/// What a channel measures: a component of q = [eta (6); nu (6); nu_dot (6)] of the true run, where
/// nu_dot is the model's state derivative (StateDerivative) at the sampled state and command.
enum class Quantity : int {
  kX, kY, kZ, kPhi, kTheta, kPsi,           // eta: NED position [m], Euler angles [rad]
  kU, kV, kW, kP, kQ, kR,                   // nu: body velocity [m/s], angular rate [rad/s]
  kUdot, kVdot, kWdot, kPdot, kQdot, kRdot  // nu_dot [m/s^2, rad/s^2]
};
// clang-format on

/// One sensor channel: measured = true + bias + noise_std * n_k with n_k ~ N(0, 1) white and
/// independent across channels and samples; then wrapped into (-pi, pi] when wrap_angle.
struct SensorChannel {
  std::string name;    ///< channel name, e.g. "w"
  std::string unit;    ///< header spelling, e.g. "m_s"
  std::string sensor;  ///< the instrument, e.g. "DVL" (documentation only)
  Quantity quantity = Quantity::kU;
  double noise_std = 0.0;   ///< standard deviation of the white noise, in `unit` (>= 0)
  double bias = 0.0;        ///< constant offset, in `unit`
  bool wrap_angle = false;  ///< report the angle in (-pi, pi] (an IMU's heading)
};

struct SensorSuite {
  double sample_time_s = 0.01;  ///< 100 Hz, as on the book's vehicle (Sect. 3.6.4)
  std::vector<SensorChannel> channels;
};

/// The book's instruments, noise-free and unbiased, 16 channels in this order:
///   DVL   u v w [m_s]           body velocity over ground (bottom track)
///   IMU   p q r [rad_s]         body angular rate
///   IMU   phi theta psi [rad]   attitude; psi wrapped into (-pi, pi]
///   IMU   ax ay az [m_s2]       u_dot v_dot w_dot (see below)
///   IMU   pdot qdot rdot [rad_s2]  angular acceleration (the book reads r_dot off the IMU, Fig. 3.27)
///   depth z [m]                 NED depth of the body origin
/// ax, ay, az are the derivatives of the body-frame velocity components, not an accelerometer's
/// specific force: no gravity, no omega x v transport term, the sensor at the body origin.
SensorSuite BookSensors();

/// BookSensors with illustrative noise and bias (the book gives no sensor data sheet):
///   u v w 0.005 / 0.002 m/s; p q r 0.002 / 0.001 rad/s; phi theta psi 0.003 / 0.005 rad;
///   ax ay az 0.02 / 0.01 m/s^2; pdot qdot rdot 0.05 / 0.01 rad/s^2; z 0.005 / 0.01 m (std / bias).
SensorSuite NoisyBookSensors();

/// Throws InputError naming `source` on a bad suite (sample time, names, units, negative noise).
void ValidateSensorSuite(const SensorSuite& s, const std::string& source);

/// Samples `truth` (every sample; it must lie on the grid k * sensors.sample_time_s) of
/// `scenario` run on `model`. nu_dot is evaluated with the scenario's disturbance and current.
/// Draws 1 normal per channel per sample from `rng`, sample by sample, channel by channel (a
/// truncated run gets the same noise on the samples it keeps). Throws InputError on a bad suite
/// or a truth off the grid.
IdentificationData Measure(const Model& model, const Scenario& scenario, const SimulationResult& truth,
                           const SensorSuite& sensors, std::mt19937_64& rng, const std::string& source);

/// Standard normal draws from a std::mt19937_64 by the Marsaglia polar method: unlike
/// std::normal_distribution (whose algorithm each standard library chooses) it gives the same
/// numbers with every compiler and library.
double StandardNormal(std::mt19937_64& rng);

// ---------------------------------------------------------------------------------------------
// Experiments

/// A simulated experiment: what was run, the true run, and what the sensors recorded.
struct Experiment {
  std::string name;         ///< e.g. "heave_step_10N", "yaw_constant_2.7V"
  Scenario scenario;        ///< the open-loop scenario simulated (duration as truncated)
  SimulationResult truth;   ///< the true run on the sensors' grid
  IdentificationData data;  ///< the sensors' record of it (data.source = name)
};

/// Dormand-Prince 5(4) with rtol 1e-9, atol 1e-12: identification wants the data's own error far
/// below any sensor noise, unlike the book's ode45 setting (rtol 1e-3) of the default solver.
SolverOptions IdentificationSolver();

/// Settings every experiment shares.
struct ExperimentSetup {
  SensorSuite sensors = BookSensors();
  SolverOptions solver = IdentificationSolver();
};

/// The unit command direction (n, largest |entry| = 1) for a pure heave force (dof 2) or a pure
/// yaw moment (dof 5), signed so that the force or moment is positive (down, or starboard turn).
/// For a six-thruster vehicle on which the book's choice gives no force or moment in X, Y and
/// (heave) K or (yaw) Z, M, that choice: heave T3 = T4 = +1; yaw T1, T2, T5, T6 = +-1 with the
/// sign of each one's yaw entry, T3 = T4 = 0 ((-1, +1, 0, 0, -1, +1) on the benchmark, Eq. 3.8,
/// which leaves a roll moment of 0.310 cos(45 deg) N m per V: T3, T4 are not used, as in the
/// book). Otherwise the minimum-norm command for the unit wrench (pseudo-inverse of T f_T).
/// Throws InputError when the vehicle cannot produce the force or moment.
VecX CommandPattern(const Model& model, int dof);

/// Heave step (Sect. 3.6.4.1): commands s * pattern with s set so that the heave thrusters give
/// total_force_N in Z (5 V on each of T3, T4 on the benchmark, f_T = 1 N/V), from rest at the
/// surface (z = 0). The run ends at the first sample with z >= stop_depth_m (the book's 1 m test
/// depth; the tank is 1.8 m deep) or at duration_s.
struct HeaveStepOptions {
  double total_force_N = 10.0;
  double stop_depth_m = 1.0;  ///< infinity: run the whole duration
  double duration_s = 60.0;
  VecX pattern;  ///< n; empty: CommandPattern(model, 2)
};

/// One run per command, each from rest: commands V * pattern held for duration_s, long enough
/// for the yaw rate to settle (Fig. 3.22). On the benchmark r is within 1e-5 of its steady value
/// by 15 s; what remains is a ripple of up to 1e-5 rad/s from the undamped roll oscillation that
/// the pattern's roll moment starts (docs/model.md, erratum 11).
struct YawConstantOptions {
  std::vector<double> commands_V = {1.3, 1.5, 1.7, 1.9, 2.1, 2.3, 2.5, 2.7};
  double duration_s = 30.0;
  VecX pattern;  ///< n; empty: CommandPattern(model, 5)
};

/// Commands amplitude_V sin(2 pi frequency_hz t) * pattern from rest, linear between 100 Hz
/// knots (the interpolation error, A (2 pi f h)^2 / 8, is 1.4e-5 V at 2.9 V, 0.1 Hz). The book's
/// amplitudes are 2.7 V and 2.9 V. It says "10 Hz"; at 10 Hz the yaw inertia (7 kg m^2 on the
/// benchmark) would filter the moment down to about 1 % of the steady rate, while the book's
/// sine reaches 0.385 / 0.435 = 89 % of it, so the default is 0.1 Hz (period 10 s).
struct YawSineOptions {
  double amplitude_V = 2.7;
  double frequency_hz = 0.1;
  double duration_s = 60.0;
  VecX pattern;  ///< n; empty: CommandPattern(model, 5)
};

/// Free decay (Sects. 3.2-3.3): commands zero, the vehicle released with nu(dof) =
/// initial_velocity and eta(dof) = initial_displacement, all else at rest. The springs and the
/// pendulum of the book's rigs are not modelled: a displacement decays only in roll and pitch
/// (restoring moments), and on the benchmark those have no damping (docs/model.md, erratum 11).
struct FreeDecayOptions {
  int dof = 2;                        ///< 0..5: surge, sway, heave, roll, pitch, yaw
  double initial_velocity = 0.3;      ///< [m/s] or [rad/s]
  double initial_displacement = 0.0;  ///< [m] or [rad]
  double duration_s = 30.0;
};

/// Each simulates on `model`, then samples with setup.sensors drawing from `rng`. Durations are
/// rounded up to whole sample periods. Throw InputError naming the experiment on bad options.
Experiment HeaveStep(const Model& model, const HeaveStepOptions& options, const ExperimentSetup& setup,
                     std::mt19937_64& rng);
std::vector<Experiment> YawConstant(const Model& model, const YawConstantOptions& options,
                                    const ExperimentSetup& setup, std::mt19937_64& rng);
Experiment YawSine(const Model& model, const YawSineOptions& options, const ExperimentSetup& setup,
                   std::mt19937_64& rng);
Experiment FreeDecay(const Model& model, const FreeDecayOptions& options, const ExperimentSetup& setup,
                     std::mt19937_64& rng);

}  // namespace rovbench
