# Thruster 5 lost at 20 s, in the middle of the book's transient (x_d = y_d = 2 m from rest), in the
# steady 0.2 m/s north-east current of current_disturbance.yaml. The allocator learns of the fault
# 0.5 s later and redistributes over the five thrusters left; without `fault_aware` it goes on
# commanding T5. docs/thrusters.md reports both runs (scripts/plant_effects.py).
duration_s: 300
control_period_s: 0.01
reference:
  setpoint: {x: 2, y: 2}
current_ned_m_s: [0.1414, 0.1414, 0]
faults:
  - {thruster: 5, at_s: 20, kind: lost}
allocation: {method: pseudoinverse, fault_aware: true, detection_delay_s: 0.5}
controllers:
  - {type: pid-p}
