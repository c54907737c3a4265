# rovbench benchmark suite, version 1 (docs/suite.md). Frozen: a change to any scenario, criterion or
# reference value makes a new version (rovbench-v2.yaml), so that scores of v1 stay comparable. The
# scorecard records this file's SHA-256 (with the files it names).
#
# Each scenario is a closed-loop scenario (docs/file-formats.md) with
#   success:   upper bounds on metrics; a run that misses one, or fails, scores 0
#   reference: the scored metrics and their reference values r: a metric m scores r / (r + m)
#              (1/2 at m = r). v1's reference values are the tuned PID-P's metrics on v1, rounded to
#              two significant figures (a floor where PID-P's value is near zero), fixed here.
#   family:    a seeded sample of drawn vehicles (docs/montecarlo.md uncertainty keys), scored by its
#              success rate and the median and 95th percentile of the metrics
#   plant_vehicle: the plant when it is not the benchmark ROV; controllers are still designed on the
#              benchmark ROV
# Angles in rad, positions in m (z down), times in s.
suite: rovbench
version: 1
description: >-
  The Chin & Lau (2020) benchmark ROV: the book's task, currents, manoeuvres, a survey, waves,
  sensors, model uncertainty, thruster dynamics and faults, a tether and a heavy vehicle.
scenarios:
  - name: book_task
    description: the book's Chapter 4 task in still water, x_d = y_d = 2 m
    weight: 2
    scenario:
      duration_s: 300
      reference: {setpoint: {x: 2, y: 2}}
    success: {position_final: 0.05, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_iae: 15, position_steady_state: 0.01, heading_iae: 6.4, effort: 530}

  - name: current_north
    description: the book's task in a 0.2 m/s current towards north
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      current_ned_m_s: [0.2, 0, 0]
    success: &setpoint_success {position_final: 0.1, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_iae: 15, position_steady_state: 0.01, heading_iae: 3.7, effort: 4100}

  - name: current_east
    description: the book's task in a 0.2 m/s current towards east
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      current_ned_m_s: [0, 0.2, 0]
    success: *setpoint_success
    reference: {position_iae: 14, position_steady_state: 0.01, heading_iae: 7, effort: 2600}

  - name: current_south
    description: the book's task in a 0.2 m/s current towards south
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      current_ned_m_s: [-0.2, 0, 0]
    success: *setpoint_success
    reference: {position_iae: 15, position_steady_state: 0.01, heading_iae: 12, effort: 4100}

  - name: current_west
    description: the book's task in a 0.2 m/s current towards west
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      current_ned_m_s: [0, -0.2, 0]
    success: *setpoint_success
    reference: {position_iae: 16, position_steady_state: 0.01, heading_iae: 5.8, effort: 2800}

  - name: decoupled_manoeuvre
    description: Fig. 1.3's manoeuvre to (2, 2, 1) m, one degree of freedom at a time, with speed limits
    scenario:
      duration_s: 300
      reference:
        decoupled: {target: {x: 2, y: 2, z: 1}, hold_s: 10}
        limits: {speed_m_s: 0.1, acceleration_m_s2: 0.02, angular_rate_rad_s: 0.1, angular_accel_rad_s2: 0.02}
    success: {position_final: 0.1, position_max: 0.5, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_iae: 1.3, position_max: 0.054, heading_iae: 0.94, effort: 280}

  - name: depth_step
    description: a 2 m depth step from rest
    scenario:
      duration_s: 120
      reference: {setpoint: {z: 2}}
    success: *setpoint_success
    reference: {position_iae: 10, position_settling: 35, heading_iae: 0.1, effort: 300}

  - name: heading_step
    description: a 90 degree heading step on the spot
    scenario:
      duration_s: 120
      reference: {setpoint: {psi: 1.5707963267948966}}
    success: {position_max: 0.5, max_roll: 0.3, max_pitch: 0.3}
    settle_band: {heading_rad: 0.02}
    reference: {heading_iae: 7.3, heading_settling: 41, position_max: 0.01, effort: 21}

  - name: lawnmower_survey
    description: a lawnmower survey at 1 m depth, 6 m legs 2 m apart, at 0.2 m/s
    scenario:
      duration_s: 300
      reference:
        waypoints:
          - {pose: {z: 1}}
          - {pose: {x: 6, z: 1}}
          - {pose: {x: 6, y: 2, z: 1}}
          - {pose: {y: 2, z: 1}}
          - {pose: {y: 4, z: 1}}
          - {pose: {x: 6, y: 4, z: 1}}
        limits: {speed_m_s: 0.2, acceleration_m_s2: 0.05}
    success: {position_final: 0.1, position_max: 1.0, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_rms: 0.057, position_max: 0.15, heading_rms: 0.01, effort: 2400}

  - name: station_keeping_waves
    description: station keeping at 1 m depth under a wave-like sinusoidal wrench in a Gauss-Markov current
    scenario:
      duration_s: 200
      initial_state: [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
      reference: {setpoint: {z: 1}}
      disturbance:
        frame: earth
        sinusoid:
          offset: [0, 0, 0, 0, 0, 0]
          amplitude: [20, 10, 15, 0, 0, 2]
          frequency_rad_s: [0.785, 0.785, 0.785, 0, 0, 0.785]
          phase_rad: [0, 1.0, 0.5, 0, 0, 2.0]
      current:
        gauss_markov:
          speed: {mean: 0.1, time_constant_s: 60, noise_intensity: 0.01, min: 0, max: 0.3}
          direction: {mean: 0.7854, time_constant_s: 120, noise_intensity: 0.02}
          step_s: 1
          seed: 11
    success: {position_max: 0.5, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_rms: 0.18, position_max: 0.3, heading_rms: 0.21, effort: 11000}

  - name: measurement_noise
    description: the book's task with white noise on the measured state
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      noise:
        std: [0.02, 0.02, 0.02, 0.005, 0.005, 0.01, 0.01, 0.01, 0.01, 0.005, 0.005, 0.005]
        seed: 13
    success: *setpoint_success
    reference: {position_iae: 15, position_steady_state: 0.01, heading_iae: 6.5, effort: 1700}

  - name: sensors_ekf
    description: the book's task from the sensors (DVL, gyro, attitude, depth, position fixes) through the EKF
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      noise: {seed: 17}
      observation:
        mode: sensors+ekf
        sensors:
          position_fix: {enabled: true, rate_hz: 1, noise_std: 0.1}
    success: {position_final: 0.2, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_iae: 16, position_steady_state: 0.022, heading_iae: 6.5, effort: 800}

  - name: uncertain_vehicles
    description: the book's task on 20 vehicles with +-30 % added mass and damping
    weight: 2
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
    family:
      samples: 20
      seed: 2020
      min_success_rate: 0.9
      uncertainty:
        added_mass: {relative_uniform: 0.3}
        linear_damping: {relative_uniform: 0.3}
        quadratic_damping: {relative_uniform: 0.3}
    success: *setpoint_success
    reference: {position_iae: 14, position_steady_state: 0.01, heading_iae: 6.8, effort: 510}

  - name: thruster_dynamics
    description: the book's task with first-order thrusters (0.2 s lag), 0.5 V dead zones and 80 % reverse thrust
    plant_vehicle: ../vehicles/chin2020_thruster_dynamics.yaml
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
    success: *setpoint_success
    reference: {position_iae: 15, position_steady_state: 0.01, heading_iae: 7, effort: 1200}

  - name: lost_thruster
    description: station keeping at 1 m depth in a 0.1 m/s current; thruster 5 is lost at 30 s
    scenario:
      duration_s: 200
      initial_state: [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]
      reference: {setpoint: {z: 1}}
      current_ned_m_s: [0.0707, 0.0707, 0]
      faults:
        - {thruster: 5, at_s: 30, kind: lost}
      allocation: {method: pseudoinverse, fault_aware: true, detection_delay_s: 1}
    success: {position_max: 1.0, max_roll: 0.3, max_pitch: 0.3}
    reference: {position_rms: 0.013, position_max: 0.023, max_roll: 0.01, effort: 830}

  - name: tether_current
    description: the book's task on a 30 m tether in a 0.2 m/s current
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2}}
      current_ned_m_s: [0.1414, 0.1414, 0]
      tether:
        length_m: 30
        diameter_m: 0.02
        wet_weight_N_m: 0.1
        axial_stiffness_N: 3.0e5
        damping_N_s: 75
        nodes: 20
        anchor_ned_m: [-15, 0, -10]
        attachment_body_m: [0, 0, -0.2]
    success: *setpoint_success
    reference: {position_iae: 14, position_steady_state: 0.01, heading_iae: 3.6, effort: 2700}

  - name: heavy_vehicle
    description: the book's task at 1 m depth on a vehicle 2 % heavier than buoyant
    plant_vehicle: ../vehicles/chin2020_heavy_2pct.yaml
    scenario:
      duration_s: 200
      reference: {setpoint: {x: 2, y: 2, z: 1}}
    success: *setpoint_success
    reference: {position_iae: 16, position_steady_state: 0.01, heading_iae: 6.4, effort: 3600}
