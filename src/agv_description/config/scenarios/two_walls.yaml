# Suite: LANDMARKS ON TWO WALLS. Three diamonds on the +y wall and two on the +x wall (facing -x).
# Robot 1 drives +x on y = 0.9 m towards the +x wall, robot 2 drives -x on y = 2.3 m away from it,
# static robot 3 stands between them. Stresses landmark geometry with two normals (the EKF's
# diamond poses, the BT's choice of landmark in an L-shaped layout), landmarks behind a robot.
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: two_walls
duration_s: 48.0          # start delay + 34.3 s of leader motion + about 8 s to settle
start_time_s: 5.0

arena:                    # 4 x 3 m, the paper lab
  x_min: 0.0
  x_max: 4.0
  y_min: 0.0
  y_max: 3.0
  wall_y: 3.0

landmarks:                # three diamonds on the +y wall, two on the +x wall
  dictionary: DICT_5X5_1000
  square_length_m: 0.12
  marker_length_m: 0.08
  items:
    - {id: 1, marker_ids: [500, 501, 502, 503], x: 0.8, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 2, marker_ids: [504, 505, 506, 507], x: 2.0, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 3, marker_ids: [508, 509, 510, 511], x: 3.2, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 4, marker_ids: [512, 513, 514, 515], x: 4.0, y: 0.8, z: 0.33, normal_yaw: 3.141592653589793}
    - {id: 5, marker_ids: [516, 517, 518, 519], x: 4.0, y: 1.9, z: 0.33, normal_yaw: 3.141592653589793}

robots:
  - id: 1
    moving: true
    initial_pose: {x: 0.8, y: 0.9, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.8, y: 0.9, theta: 0.0}, end: {x: 3.2, y: 0.9, theta: 0.0}, v_m_s: 0.07}
  - id: 2
    moving: true
    initial_pose: {x: 3.2, y: 2.3, theta: 3.141592653589793}
    trajectory:
      - {type: line, start: {x: 3.2, y: 2.3, theta: 3.141592653589793}, end: {x: 0.8, y: 2.3, theta: 3.141592653589793}, v_m_s: 0.07}
  - id: 3
    moving: false
    initial_pose: {x: 2.0, y: 1.6, theta: 0.0}

static_obstacles: []
