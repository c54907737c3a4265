// One controller sample of the closed loop (private to src/sim): shared by RunClosedLoop and the
// batched closed loop's per-lane engine, so that both check and allocate a controller's output alike.
#pragma once

#include "rovbench/control/allocation.h"
#include "rovbench/control/controller.h"

namespace rovbench::sim_detail {

/// The controller's output at t [s] for what it measured: a wrench (Update) allocated by
/// `allocator`, or commands (UpdateCommands) that are only saturated by the plant's limits; `a`
/// receives the commands and what they deliver, and the controller its OnAllocation. Returns the
/// wrench the controller asked for [N, N m] (for commands, T F_T u before saturation). RunError
/// naming the time for a non-finite wrench or command, or a wrong number of commands: none of them
/// reaches the thrusters.
Vec6 ControllerStep(const Model& plant, Controller& controller, const Allocator& allocator, double t,
                    double dt, const Vec12& measured, const Reference& ref, AllocationResult* a);

}  // namespace rovbench::sim_detail
