# Steps in the thruster commands, a 0.3 m/s current from the north-east and a sinusoidal
# disturbance in the earth frame: every part of a scenario file in one place.
duration_s: 120
sample_time_s: 0.05
initial_state: [0, 0, 2, 0, 0, 0.7854, 0, 0, 0, 0, 0, 0]
inputs:
  steps:
    - {t_s: 0, commands_V: [0, 0, 0, 0, 20, 20]}
    - {t_s: 40, commands_V: [0, 0, 5, 5, 20, 20]}
    - {t_s: 80, commands_V: [0, 0, 0, 0, 0, 0]}
current_ned_m_s: [-0.2121, -0.2121, 0]
disturbance:
  frame: earth
  sinusoid:
    amplitude: [0, 0, 2, 0, 0, 0]
    frequency_rad_s: [0, 0, 0.5, 0, 0, 0]
solver: {method: dopri5, rtol: 1.0e-6, atol: 1.0e-9}
