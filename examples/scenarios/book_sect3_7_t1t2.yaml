# Chin & Lau (2020) Sect. 3.7: the benchmark model driven by T1 and T2 at 5 V (Figs. 3.30-3.31).
# T1 and T2 are tilted 45 deg, so the pair dives (tau_z = 7.07 N) and pitches the nose up against
# the restoring couple (tau_theta = 2.79 N m, trim theta = 0.0096 rad).
duration_s: 300
sample_time_s: 0.1
inputs:
  constant_V: [5, 5, 0, 0, 0, 0]
