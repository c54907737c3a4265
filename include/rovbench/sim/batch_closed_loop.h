// The closed loop of sim/closed_loop.h for many vehicles at once, on the SIMD lanes of the batched
// plant (sim/batch_plant.h; docs/batch.md): every lane its own vehicle, controller, allocation,
// environment and initial state, all sharing the scenario's timing and reference. What comes back
// per lane is what a study keeps of a run: its metrics (sim/metrics.h), the count of saturated
// samples and the final state, or why it failed.
//
// Two engines share the batched plant:
// - the vectorised laws: PID-P (Sect. 4.2, Fig. 4.3), PD with gravity compensation (Eq. 4.4,
//   erratum 4) and vectorial backstepping (Fossen 2011 Ch. 13, with alpha_dot in closed form), each
//   with the pseudo- or weighted-inverse allocation (Eqs. 1.40-1.41) and the metrics, computed on the
//   lanes in one pass per sample;
// - any other controller (MPC, fuzzy, a user's): called per lane at each sample, its wrench allocated
//   by its own Allocator, the plant still stepped on the lanes.
// Each lane agrees with RunClosedLoop of the same vehicle and controller to the batched plant's
// agreement (about 1e-12 relative over the 300 s book task; tests/sim/batch_closed_loop_test.cc); a
// lane's result is the same bit for bit whatever the batch size and its place in the batch, for a
// given instruction set.
#pragma once

#include <string>
#include <vector>

#include "rovbench/control/allocation.h"
#include "rovbench/control/controller.h"
#include "rovbench/sim/closed_loop.h"
#include "rovbench/sim/metrics.h"

namespace rovbench {

/// One run of the batch. The pointers must outlive the call; the controller is used by this lane
/// only (it keeps state).
struct BatchLane {
  const Model* plant = nullptr;          ///< the vehicle in the water
  Controller* controller = nullptr;      ///< built on its design model (often not `plant`)
  const Allocator* allocator = nullptr;  ///< from the controller's wrench to commands [V]
  Environment environment;               ///< this lane's current and disturbance
  Vec12 initial_state = Vec12::Zero();   ///< [m, rad, m/s, rad/s]
};

struct BatchLaneResult {
  bool ok = false;
  std::string reason;          ///< why the run failed, with the time (as RunClosedLoop's RunError says it)
  ClosedLoopMetrics metrics;   ///< ComputeMetrics of the run's log (ok runs only)
  long saturated_samples = 0;  ///< samples with a command on a limit
  Vec12 final_state = Vec12::Zero();  ///< the state at the last sample (or the last good one)
  bool vectorised = false;            ///< the controller ran on the lanes (else per lane)
  /// With record_logs: the run's log as RunClosedLoop writes it (t, states, commands, reference,
  /// tau_demand, tau_unmet, saturated_samples; no thrust, estimate or extension rows: the batch has
  /// ideal thrusters and no filter), up to the failure for a failed lane. Else empty.
  ClosedLoopResult log;
};

/// Why the scenario cannot run batched ("" when it can): thruster faults, an observation other than
/// the noise-free true state, the DOPRI5 plant solver. (A lane's vehicle and environment are
/// checked by UnbatchableOption, sim/batch_plant.h.)
std::string UnbatchableScenario(const ClosedLoopScenario& scenario);

/// Whether a lane's controller and allocator run vectorised: a PidPController, PdGravityController
/// or BacksteppingController (exactly those types) with a pseudo- or weighted-inverse allocator
/// whose thrusters span every wrench (rank 6).
bool VectorisedLaw(const Controller& controller, const Allocator& allocator);

/// Runs every lane over the scenario's duration, period, substeps and reference (its environment
/// and initial state are each lane's). InputError when the scenario or a lane does not batch
/// (UnbatchableScenario, UnbatchableOption), a pointer is null or the lanes' thruster counts differ.
/// A lane that fails (non-finite state or wrench, Euler singularity, a controller's RunError) is
/// recorded with its reason; the others complete. Controllers that are not vectorised get Reset,
/// Start and Stop as in RunClosedLoop.
/// record_logs keeps every lane's full log (12 + n + 18 rows per sample: 6.5 MB per lane for the
/// 300 s book task), for callers that compute other metrics (the suite's).
std::vector<BatchLaneResult> RunBatchClosedLoop(const ClosedLoopScenario& scenario,
                                                const std::vector<BatchLane>& lanes,
                                                bool record_logs = false);

}  // namespace rovbench
