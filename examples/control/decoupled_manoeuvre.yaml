# Sect. 1.6, Fig. 1.3: reach (x, y, z) = (2, 2, 1) m by a horizontal straight line at the start
# depth, facing the target, then a vertical line at constant heading; measurement noise on the
# position and heading (DVL/depth/compass-like levels) with a fixed seed.
duration_s: 300
reference:
  decoupled:
    target: {x: 2, y: 2, z: 1}
    hold_s: 10
  limits: {speed_m_s: 0.1, acceleration_m_s2: 0.02, angular_rate_rad_s: 0.1, angular_accel_rad_s2: 0.02}
noise:
  std: [0.005, 0.005, 0.005, 0.001, 0.001, 0.002, 0.002, 0.002, 0.002, 0.001, 0.001, 0.001]
  seed: 7
allocation: {method: constrained}
