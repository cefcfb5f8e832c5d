# Suite: A NARROW PASSAGE BETWEEN TWO STATIC ROBOTS. Static robots 8 and 9 stand 1.1 m apart across
# robot 1's straight path y = 1.5 m (0.7 m free between their bodies; the path passes 0.55 m from
# each centre: outside r, inside R). Stresses the APF's balanced repulsion from two sides (it must
# not stop or oscillate in the gap), the detection of two robots at once, ids beyond 4 (8, 9).
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: narrow_passage
duration_s: 50.0          # start delay + 37.1 s of leader motion + about 8 s to settle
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
    initial_pose: {x: 0.7, y: 1.5, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.7, y: 1.5, theta: 0.0}, end: {x: 3.3, y: 1.5, theta: 0.0}, v_m_s: 0.07}
  - id: 8
    moving: false
    initial_pose: {x: 2.0, y: 0.95, theta: 1.5707963267948966}
  - id: 9
    moving: false
    initial_pose: {x: 2.0, y: 2.05, theta: -1.5707963267948966}

static_obstacles: []
