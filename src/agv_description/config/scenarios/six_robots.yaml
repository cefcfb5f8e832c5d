# Suite: SIX ROBOTS (THREE MOVING) IN A 6 x 4 m ARENA WITH SIX LANDMARKS. Moving robots 3, 7 and 11
# (ids not 1-2): 3 drives +x on y = 1.2 m and 7 drives -x on y = 2.0 m (0.8 m apart, both at x = 3.0
# 20 s after the start), 11 drives +y on x = 3.0 m across both lines (at y = 2.0 about 21 s after the
# start). Static robots 1, 14, 16: 16 stands between the two lines (0.4 m from each: inside r). Stresses
# a large team (more devices in view, more obstacles per robot), three-way conflicts, a larger arena
# (landmarks farther away), high robot ids (16: marker ids 151-160).
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: six_robots
duration_s: 55.0          # start delay + 40 s of leader motion + 10 s to settle
start_time_s: 5.0

arena:                    # 6 x 4 m
  x_min: 0.0
  x_max: 6.0
  y_min: 0.0
  y_max: 4.0
  wall_y: 4.0

landmarks:                # six diamonds on the +y wall, 0.9 m apart
  dictionary: DICT_5X5_1000
  square_length_m: 0.12
  marker_length_m: 0.08
  items:
    - {id: 1, marker_ids: [500, 501, 502, 503], x: 0.75, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 2, marker_ids: [504, 505, 506, 507], x: 1.65, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 3, marker_ids: [508, 509, 510, 511], x: 2.55, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 4, marker_ids: [512, 513, 514, 515], x: 3.45, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 5, marker_ids: [516, 517, 518, 519], x: 4.35, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 6, marker_ids: [520, 521, 522, 523], x: 5.25, y: 4.0, z: 0.33, normal_yaw: -1.5707963267948966}

robots:
  - id: 3
    moving: true
    initial_pose: {x: 1.2, y: 1.2, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 1.2, y: 1.2, theta: 0.0}, end: {x: 4.8, y: 1.2, theta: 0.0}, v_m_s: 0.09}
  - id: 7
    moving: true
    initial_pose: {x: 4.8, y: 2.0, theta: 3.141592653589793}
    trajectory:
      - {type: line, start: {x: 4.8, y: 2.0, theta: 3.141592653589793}, end: {x: 1.2, y: 2.0, theta: 3.141592653589793}, v_m_s: 0.09}
  - id: 11
    moving: true
    initial_pose: {x: 3.0, y: 0.5, theta: 1.5707963267948966}
    trajectory:
      - {type: line, start: {x: 3.0, y: 0.5, theta: 1.5707963267948966}, end: {x: 3.0, y: 3.3, theta: 1.5707963267948966}, v_m_s: 0.07}
  - id: 1
    moving: false
    initial_pose: {x: 2.0, y: 3.0, theta: 0.0}
  - id: 14
    moving: false
    initial_pose: {x: 4.2, y: 0.6, theta: 1.5707963267948966}
  - id: 16
    moving: false
    initial_pose: {x: 2.2, y: 1.6, theta: 3.141592653589793}

static_obstacles: []
