# rovbench vehicle file (docs/file-formats.md). SI units; body axes x forward, y starboard, z down.
# The benchmark ROV 2 % heavier than buoyant (1.5 kg of ballast at the centre of gravity: weight
# 750.465 N against a buoyancy of 735.75 N); the suite's heavy_vehicle scenario (suites/rovbench-v1.yaml).
name: "chin2020_heavy_2pct"
mass_kg: 76.5
gravity_m_s2: 9.81
weight_N: 750.465
buoyancy_N: 735.75
inertia_kg_m2:
  - [2.51, 0, 0]
  - [0, 3.38, 0.01]
  - [0, 0.01, 1.73]
center_of_gravity_m: [0, 0, 0]
center_of_buoyancy_m: [0, 0, -0.397]
added_mass_si: [20.392, 53.435, 126.144, 2.802, 13.703, 5.263]
linear_damping_si: [3.221, 3.291, 5.682, 0, 0, 0]
quadratic_damping_si: [105.3, 139.6, 273.8, 0, 0, 6.079]
thrusters:
  gain_N_per_V: 1
  command_min_V: [-100, -100, -100, -100, -100, -100]
  command_max_V: [100, 100, 100, 100, 100, 100]
  configuration_matrix:
    - [0, 0, 0, 0, 0.7071067811865476, 0.7071067811865476]
    - [-0.7071067811865476, 0.7071067811865476, 0, 0, 0.7071067811865475, -0.7071067811865475]
    - [0.7071067811865476, 0.7071067811865476, 1, 1, 0, 0]
    - [0.10960155108391487, -0.10960155108391487, -0.275, 0.275, 0, 0]
    - [0.278953625178093, 0.278953625178093, -0.0355, -0.0355, 0.3044094693008087, 0.3044094693008087]
    - [-0.27895362517809297, 0.27895362517809297, 0, 0, -0.4670440289737146, 0.4670440289737146]
