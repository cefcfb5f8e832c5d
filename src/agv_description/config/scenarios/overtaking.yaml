# Suite: OVERTAKING. Robot 4's leader (0.09 m/s) starts 0.8 m behind robot 2's (0.04 m/s) on the same
# line y = 1.5 m and must pass it: the gap closes about 16 s after the start, robot 4's leader ends
# 0.6 m beyond robot 2's end (at least r + 2 x 5 cm: both can reach their goals; run_experiment --check). Stresses a same-direction conflict (the APF pushes the follower back
# along its path: it must go round), a target ahead that moves away slowly, ids 2 and 4 swapped in speed.
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: overtaking
duration_s: 55.0          # start delay + 35 s of the slower leader + 15 s to settle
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
  - id: 4
    moving: true
    initial_pose: {x: 0.6, y: 1.5, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.6, y: 1.5, theta: 0.0}, end: {x: 3.4, y: 1.5, theta: 0.0}, v_m_s: 0.09}
  - id: 2
    moving: true
    initial_pose: {x: 1.4, y: 1.5, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 1.4, y: 1.5, theta: 0.0}, end: {x: 2.8, y: 1.5, theta: 0.0}, v_m_s: 0.04}

static_obstacles: []
