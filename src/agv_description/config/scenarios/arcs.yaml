# Suite: CURVED LEADERS (ARCS) WITH START HEADINGS OFF THE PATH. Robot 1: a quarter circle (radius
# 1 m, turning left) then a line up to y = 2.5 m; robot 2: a quarter circle from the upper right down
# to (2.3, 1.3) then a line down. Both robots start turned 0.8 rad (46 deg) away from their leader's
# first heading. Stresses the tracking law on curvature (omega_d != 0), the initial heading error,
# multi-segment leaders, and two curved paths that come within 0.5 m of each other near (2.1, 1.5).
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: arcs
duration_s: 53.0          # start delay + 39.5 s of leader motion + about 8 s to settle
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
  - id: 1
    moving: true
    initial_pose: {x: 1.0, y: 0.7, theta: -0.8}
    trajectory:
      - {type: arc, start: {x: 1.0, y: 0.7, theta: 0.0}, v_m_s: 0.06, omega_rad_s: 0.06, duration_s: 26.18}
      - {type: line, start: {x: 2.0, y: 1.7, theta: 1.5707963267948966}, end: {x: 2.0, y: 2.5, theta: 1.5707963267948966}, v_m_s: 0.06}
  - id: 2
    moving: true
    initial_pose: {x: 3.3, y: 2.3, theta: 2.341592653589793}
    trajectory:
      - {type: arc, start: {x: 3.3, y: 2.3, theta: 3.141592653589793}, v_m_s: 0.06, omega_rad_s: 0.06, duration_s: 26.18}
      - {type: line, start: {x: 2.3, y: 1.3, theta: -1.5707963267948966}, end: {x: 2.3, y: 0.5, theta: -1.5707963267948966}, v_m_s: 0.06}

static_obstacles: []
