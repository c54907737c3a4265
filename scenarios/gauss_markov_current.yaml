# The book's task in a current that wanders: a first-order Gauss-Markov speed about 0.2 m/s and
# direction about north-east (Fossen 2011, Sect. 8.3), knots every second, seeded, and weaker with
# depth. docs/environment.md gives the model and what the parameters mean.
duration_s: 300
control_period_s: 0.01
reference:
  setpoint: {x: 2, y: 2}
current:
  gauss_markov:
    speed: {mean: 0.2, time_constant_s: 60, noise_intensity: 0.01, min: 0, max: 0.5}
    direction: {mean: 0.7854, time_constant_s: 120, noise_intensity: 0.02, min: 0, max: 1.5708}
    step_s: 1
    seed: 7
  profile: {depth_m: [0, 100], factor: [1, 0.5]}
allocation: {method: pseudoinverse}
controllers:
  - {type: pid-p}
