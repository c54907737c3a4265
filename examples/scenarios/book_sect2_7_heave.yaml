# Chin & Lau (2020) Sect. 2.7: the open-loop run of Figs. 2.24-2.25. Thrusters T3 and T4 (the
# vertical pair) at 2 V each, the others off; the book's ode45 settings. The vehicle sinks at a
# steady 0.1109 m/s (4 N = 5.682 w + 273.8 w^2) and never reaches a steady position.
duration_s: 300
sample_time_s: 0.1
initial_state: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
inputs:
  constant_V: [0, 0, 2, 2, 0, 0]
solver:
  method: dopri5
  rtol: 1.0e-3
  atol: 1.0e-6
