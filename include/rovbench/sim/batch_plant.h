// B vehicles stepped in lock step on SIMD lanes (docs/batch.md): the plant of sim/plant.h for the
// options that batch, in structure-of-arrays layout, each lane with its own vehicle (mass, inertia,
// added mass, damping, restoring terms, thruster matrix), held commands, current and disturbance,
// integrated by fixed-step RK4 (the closed loop's integrator).
//
// The right-hand side is the one of model/dynamics.h: M nu_dot + C_RB(nu) nu + C_A(nu_r) nu_r +
// D(nu_r) nu_r + g(eta) = tau + M_A nu_c_dot (Eqs. 1.29-1.34 with the current of Fossen 2011
// Sect. 10.3), eta_dot = J(eta) nu (Eq. 1.25). Lanes agree with the scalar Plant to about 1e-15
// relative per step (the vector sin/cos and the operation order differ from glibc's and Eigen's in the
// last bits; tests/sim/batch_plant_test.cc bounds the 300 s drift at 1e-12).
//
// Determinism: every lane is computed by the same vector code whatever its position and the batch
// size (the last pack is padded with copies of the last lane), so a lane's trajectory is the same
// bit for bit for any B and any lane index, for a given instruction set. The instruction set is
// chosen at run time (AVX-512, AVX2, else SSE2, or ROVBENCH_SIMD: InstructionSet()).
#pragma once

#include <string>
#include <vector>

#include "rovbench/model/dynamics.h"
#include "rovbench/sim/scenario.h"

namespace rovbench {

namespace batch_detail {
struct PlantAccess;  // the batched closed loop's kernels reach the packed storage (batch_closed_loop.cc)
}

/// Why a vehicle and environment cannot go on a batched lane ("" when they can): more than 16
/// thrusters with thruster models, a tether, a time- or depth-varying current, a disturbance that is
/// not constant in the body frame. Such runs stay on the scalar Plant. Thruster models (static maps,
/// first-order lags, propellers: model/thruster.h) batch: their states are integrated with the
/// rigid body's, as Plant does. (Thruster faults are the scenario's, sim/batch_closed_loop.h.)
std::string UnbatchableOption(const Model& model, const Environment& environment);

class BatchPlant {
 public:
  /// One lane per model, each with its environment (same count); every model must have the same
  /// number of thrusters. InputError naming the lane for an option that does not batch
  /// (UnbatchableOption), a size mismatch or an empty batch. The states start at rest at the origin,
  /// the commands at zero.
  BatchPlant(std::vector<Model> models, const std::vector<Environment>& environments);

  int size() const { return lanes_; }
  int thrusters() const { return thrusters_; }

  /// Lane b's rigid-body state x = [eta; nu] (12) [m, rad, m/s, rad/s]; its thrusters' states (if
  /// it has thruster dynamics) start where Plant::InitialState starts them, at the steady thrust of
  /// 0 V.
  void SetState(int lane, const Vec12& x);
  /// Lane b's thruster states (n; first-order: thrust [N], propeller: shaft speed [rad/s], static
  /// or ideal: 0), as Plant orders its extension states.
  VecX ThrusterStates(int lane) const;
  Vec12 State(int lane) const;
  /// Lane b's commands u [V] (n), saturated to the vehicle's limits as Plant::HoldCommands does, held
  /// until the next call: the wrench T F_T sat(u) plus the lane's disturbance is fixed until then.
  void HoldCommands(int lane, const VecX& command_V);

  /// Lane b's thrust wrench [N, N m] (6, body frame) held directly, for callers that map their
  /// actions to a wrench themselves (a learning environment's normalised wrench): the lane's constant
  /// body disturbance is added, as HoldCommands does; no saturation (the caller's wrench is taken as
  /// deliverable).
  void HoldWrench(int lane, const Vec6& thrust_wrench);
  /// A new vehicle and environment on lane b (a new episode's draw): the same checks as the
  /// constructor, the lane's failure cleared, its commands zero, its thrusters at rest; its
  /// rigid-body state is left as it was. A vehicle with thruster dynamics needs a batch constructed
  /// with one (InputError otherwise).
  void Replace(int lane, Model model, const Environment& environment);
  /// Lane b restarts from x: its failure is cleared and it runs again.
  void Restart(int lane, const Vec12& x);
  const Model& model(int lane) const { return models_[static_cast<std::size_t>(lane)]; }
  const Environment& environment(int lane) const { return environments_[static_cast<std::size_t>(lane)]; }

  /// `steps` RK4 steps of h [s] for every lane, from time t0 [s]. A lane whose state becomes
  /// non-finite or whose pitch reaches the Euler singularity (Model::euler_margin_cos) stops there:
  /// it keeps its last good state and failed(lane) says when and why; the other lanes go on.
  void Step(double t0, double h, int steps = 1);

  bool failed(int lane) const { return !failure_[static_cast<std::size_t>(lane)].empty(); }
  /// "" or the reason with the time, as the scalar plant's RunError would say it, and without the lane's
  /// index (a lane's result does not depend on where it ran).
  const std::string& failure(int lane) const { return failure_[static_cast<std::size_t>(lane)]; }

  /// The instruction set lanes run on: "avx512f", "avx2" or "sse2", the best the CPU has, or a
  /// lower one named by the environment variable ROVBENCH_SIMD (InputError for a name that is not one
  /// of those or that the CPU lacks). A plant takes it when it is constructed.
  static std::string InstructionSet();
  /// Doubles per vector register of that instruction set (8, 4 or 2).
  static int LaneWidth();

  /// The structure-of-arrays storage (batch_plant.cc hands the kernels raw pointers into it).
  struct Data {
    int padded = 0;  ///< lanes rounded up to a multiple of the widest vector (8)
    // Each array holds R rows per lane in packs of 8 lanes: row k of lane b at ((b / 8) R + k) 8 + b % 8.
    std::vector<double> x;                 ///< 12 rows: the state
    std::vector<double> tau;               ///< 6 rows: held thrust + disturbance wrench [N, N m]
    std::vector<double> m_inv;             ///< 36 rows, row-major per lane
    std::vector<double> m_rb, m_a;         ///< 36 rows each
    std::vector<double> d_l, d_q;          ///< 36 rows each (full damping matrices)
    std::vector<double> restoring;         ///< 4 rows: W - B, xm, ym, zm of g(eta) (dynamics.cc)
    std::vector<double> current;           ///< 3 rows: v_c in NED [m/s]
    std::vector<double> ok;                ///< padded: 1 while the lane runs, 0 once it stopped
    std::vector<double> fail_time;         ///< padded: when it stopped
    std::vector<unsigned char> fail_kind;  ///< padded: 1 non-finite, 2 Euler singular
    double margin_cos = 0.0;
    // Thruster dynamics (batch_kernel.h's ThrusterView), allocated only when some lane has them.
    bool dynamic = false;
    std::vector<double> th_state, th_dyn, th_kind, th_steady, th_tc, th_rate, th_c, th_b, th_matrix, th_dist;
  };

 private:
  friend struct batch_detail::PlantAccess;
  void Pack(int lane);
  void ResetThrusters(int lane);
  void EnableThrusters();

  int lanes_ = 0, thrusters_ = 0;
  int isa_ = 0;  ///< the instruction set, chosen at construction (batch_plant.cc's Isa)
  std::vector<Model> models_;
  std::vector<Environment> environments_;
  Data d_;
  std::vector<std::string> failure_;
  VecX saturated_;  ///< HoldCommands' scratch
};

}  // namespace rovbench
