# The book's claim (Sect. 4.6): under an underwater current the decentralised MPC gives a smaller
# two-norm of the position error than PID, fuzzy-logic and PI-P cascade control. The book's task
# (x_d = y_d = 2 m from rest, 300 s, controllers at 100 Hz, the MPCs at 10 Hz) in a steady 0.2 m/s
# current flowing towards the north-east (0.1414 m/s north and east); the book gives no current speed or
# direction. `rovbench compare --scenario scenarios/current_disturbance.yaml` prints the table;
# docs/control.md reports what it says.
duration_s: 300
control_period_s: 0.01
reference:
  setpoint: {x: 2, y: 2}
current_ned_m_s: [0.1414, 0.1414, 0]
allocation: {method: pseudoinverse}
controllers:
  - {type: mpc}
  - {type: mpc-central}
  - {type: pid-p}
  - {type: pid-p, preset: book, label: pid-p-book}
  - {type: fuzzy}
  - {type: pd-gravity}
  - {type: backstepping}
  - {type: backstepping-book}
