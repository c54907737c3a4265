# Chin & Lau (2020) Sects. 4.2-4.4: from rest at the origin to x_d = y_d = 2 m, 300 s, the
# controllers at 100 Hz, pseudoinverse allocation (Eq. 1.41). `rovbench compare --scenario` runs
# every controller listed (default gains unless a preset or gains are given).
duration_s: 300
control_period_s: 0.01
reference:
  setpoint: {x: 2, y: 2}
allocation: {method: pseudoinverse}
controllers:
  - {type: pid-p}
  - {type: pid-p, preset: book, label: pid-p-book}
  - {type: pd-gravity}
  - {type: backstepping}
  - {type: backstepping-book}
