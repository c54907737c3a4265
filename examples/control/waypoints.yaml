# A survey box at 1 m depth: four waypoints with a 10 s hold at each corner, then home.
duration_s: 400
reference:
  waypoints:
    - {pose: {x: 3, z: 1}, hold_s: 10}
    - {pose: {x: 3, y: 3, z: 1, psi: 1.5708}, hold_s: 10}
    - {pose: {y: 3, z: 1, psi: 3.1416}, hold_s: 10}
    - {pose: {z: 1, psi: -1.5708}, hold_s: 10}
    - {pose: [0, 0, 0, 0, 0, 0]}
  limits: {speed_m_s: 0.15, acceleration_m_s2: 0.03}
controllers:
  - {type: pid-p}
  - {type: backstepping}
