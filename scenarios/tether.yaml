# The book's task (x_d = y_d = 2 m from rest, 300 s, controllers at 100 Hz) on a 30 m umbilical from
# a tether management system 15 m behind and 10 m above the vehicle's start, in the 0.2 m/s
# north-east current of current_disturbance.yaml. Cable figures: docs/tether.md (a 20 mm
# near-neutral umbilical with an aramid strength member); the book models no tether (Sect. 3.6.1).
duration_s: 300
control_period_s: 0.01
reference:
  setpoint: {x: 2, y: 2}
current_ned_m_s: [0.1414, 0.1414, 0]
tether:
  length_m: 30
  diameter_m: 0.02
  wet_weight_N_m: 0.1
  axial_stiffness_N: 3.0e5
  damping_N_s: 75
  nodes: 20
  anchor_ned_m: [-15, 0, -10]
  attachment_body_m: [0, 0, -0.2]
allocation: {method: pseudoinverse}
controllers:
  - {type: pid-p}
