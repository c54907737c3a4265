# The benchmark ROV of Chin & Lau (2020), vehicles/chin2020_benchmark.yaml, with thrusters that are
# not ideal: each a first-order lag of 0.2 s with a 0.5 V dead zone and 20 % less thrust in reverse.
# The book gives no thruster data (its f_T = 1 N/V acts instantly, Sect. 1.3); these figures are
# illustrative, typical of small ROV thrusters (docs/thrusters.md says where they come from).
name: "chin2020_thruster_dynamics"
mass_kg: 75.0            # Table 3.11: m = 75 kg
gravity_m_s2: 9.81       # W = m g, Table 3.11
weight_N: 735.75         # Table 3.11: W = 735.75 N
buoyancy_N: 735.75       # Table 3.11: B = 735.75 N (neutrally buoyant, Sect. 3.6.1)
inertia_kg_m2:           # Table 3.11 (rigid-body mass block of M_RB): I_O about the body origin
  - [2.51, 0, 0]
  - [0, 3.38, 0.01]
  - [0, 0.01, 1.73]
center_of_gravity_m: [0, 0, 0]         # Table 3.11: x_g = y_g = z_g = 0
center_of_buoyancy_m: [0, 0, -0.397]   # Table 3.11: z_b = -0.397 m (above the CG: restoring, erratum 3)
# Table 3.11: M_A = -diag(X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot), WAMIT (Sect. 3.6.3)
added_mass_si: [20.392, 53.435, 126.144, 2.802, 13.703, 5.263]
# Table 3.11: D_L = -diag(X_u, Y_v, Z_w, K_p, M_q, N_r), CFD fits (Table 3.4, Fig. 3.9)
linear_damping_si: [3.221, 3.291, 5.682, 0, 0, 0]
# Table 3.11: D_Q = -diag(X_u|u|, ..., N_r|r|); D(nu) = D_L + D_Q diag(|nu|)
quadratic_damping_si: [105.3, 139.6, 273.8, 0, 0, 6.079]
thrusters:
  gain_N_per_V: 1          # f_T = 1 (Sect. 1.3)
  command_min_V: [-100, -100, -100, -100, -100, -100]   # saturation block, Sect. 3.7
  command_max_V: [100, 100, 100, 100, 100, 100]
  # Eq. 3.8 with alpha = beta = 45 deg and the exact lever arms 0.155, 0.275, 0.3945, 0.0355,
  # 0.4305, 0.6605 m, as the program computes them in double precision (Table 3.11 prints them
  # rounded to 3 decimals; `rovbench vehicle show` prints these exact numbers).
  configuration_matrix:
    - [0, 0, 0, 0, 0.7071067811865476, 0.7071067811865476]
    - [-0.7071067811865476, 0.7071067811865476, 0, 0, 0.7071067811865475, -0.7071067811865475]
    - [0.7071067811865476, 0.7071067811865476, 1, 1, 0, 0]
    - [0.10960155108391487, -0.10960155108391487, -0.275, 0.275, 0, 0]
    - [0.278953625178093, 0.278953625178093, -0.0355, -0.0355, 0.3044094693008087, 0.3044094693008087]
    - [-0.27895362517809297, 0.27895362517809297, 0, 0, -0.4670440289737146, 0.4670440289737146]
  dynamics:                # one model for every thruster (docs/thrusters.md)
    model: first-order
    time_constant_s: 0.2
    dead_zone_V: 0.5
    reverse_ratio: 0.8
