# The book's task against a steady 0.2 m/s current from the north: integral action (PID-P)
# settles on the target, PD with gravity compensation stands off by tau_current / Kp.
duration_s: 300
reference:
  setpoint: {x: 2, y: 2}
current_ned_m_s: [0.2, 0, 0]
controllers:
  - {type: pid-p}
  - {type: pd-gravity}
  - {type: pd-gravity, label: pd-stiff, gains: {kp: [1.2, 1.2, 1.2, 10, 10, 10], kd: [0.75, 0.75, 0.75, 5, 5, 5]}}
  - {type: backstepping}
  - {type: backstepping-book}
