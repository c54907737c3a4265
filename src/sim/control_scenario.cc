#include "rovbench/sim/control_scenario.h"

namespace rovbench {

Vec6 BookTaskSetpoint() { return (Vec6() << 2, 2, 0, 0, 0, 0).finished(); }

ClosedLoopScenario BookTaskScenario() {
  ClosedLoopScenario s;
  s.reference = ReferenceTrajectory::Setpoint(BookTaskSetpoint());
  return s;
}

}  // namespace rovbench
