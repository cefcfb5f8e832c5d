# Suite: ONE ROBOT ALONE. Robot 12 (the only robot: no other device to see or avoid) drives a line
# and a left arc. Stresses the degenerate team: the behaviour tree without any robot to track, the
# evaluation without pairs (no distances, no tracking phases), a single high id (marker ids 111-120).
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: lone_robot
duration_s: 45.0          # start delay + 31.4 s of leader motion + about 8 s to settle
start_time_s: 5.0

arena:                    # 4 x 3 m, the paper lab
  x_min: 0.0
  x_max: 4.0
  y_min: 0.0
  y_max: 3.0
  wall_y: 3.0

landmarks:                # five diamonds on the +y wall, as in paper_experiment
  dictionary: DICT_5X5_1000
  square_length_m: 0.12
  marker_length_m: 0.08
  items:
    - {id: 1, marker_ids: [500, 501, 502, 503], x: 0.6, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 2, marker_ids: [504, 505, 506, 507], x: 1.3, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 3, marker_ids: [508, 509, 510, 511], x: 2.0, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 4, marker_ids: [512, 513, 514, 515], x: 2.7, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 5, marker_ids: [516, 517, 518, 519], x: 3.4, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}

robots:
  - id: 12
    moving: true
    initial_pose: {x: 0.8, y: 1.0, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.8, y: 1.0, theta: 0.0}, end: {x: 2.4, y: 1.0, theta: 0.0}, v_m_s: 0.07}
      - {type: arc, start: {x: 2.4, y: 1.0, theta: 0.0}, v_m_s: 0.07, omega_rad_s: 0.1, duration_s: 8.5}

static_obstacles: []
