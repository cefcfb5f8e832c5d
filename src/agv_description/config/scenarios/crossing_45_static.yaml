# Suite: CROSSING AT 45 DEGREES WITH STATIC ROBOTS NEAR THE CROSSING. Robot 1 drives +x on y = 1.5 m,
# robot 2 on a 45-degree line through the same point (2.0, 1.5); both leaders reach it 17.1 s after
# the start (0.07 m/s). Static robot 3 stands 0.42 m from robot 2's path (inside r: it must swerve)
# just after the crossing, static robot 4 0.5 m beside robot 1's path. Stresses a shallow-angle
# conflict (long time inside R) with static obstacles narrowing the escape.
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: crossing_45_static
duration_s: 50.0          # start delay + 34.3 s of leader motion + about 10 s to settle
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
    initial_pose: {x: 0.8, y: 1.5, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.8, y: 1.5, theta: 0.0}, end: {x: 3.2, y: 1.5, theta: 0.0}, v_m_s: 0.07}
  - id: 2
    moving: true
    initial_pose: {x: 1.151, y: 0.651, theta: 0.7853981633974483}
    trajectory:
      - {type: line, start: {x: 1.151, y: 0.651, theta: 0.7853981633974483}, end: {x: 2.849, y: 2.349, theta: 0.7853981633974483}, v_m_s: 0.07}
  - id: 3
    moving: false
    initial_pose: {x: 2.0, y: 2.1, theta: -1.5707963267948966}
  - id: 4
    moving: false
    initial_pose: {x: 2.6, y: 1.0, theta: 3.141592653589793}

static_obstacles: []
