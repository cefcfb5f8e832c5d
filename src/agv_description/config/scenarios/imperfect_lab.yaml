# Suite: AN IMPERFECT LAB. The crossing at 90 degrees (robots 2 and 5, see crossing_90.yaml) in a
# lab as it really is: the simulator draws each robot's lens distortion, intrinsics, camera mount,
# marker placement, wheel radii and separation and servo zero, and each landmark's pose, from the
# spreads below (agv_sim.imperfections; truth for the simulator and evaluation only). Every other
# node keeps the nominal robot.yaml and this file's landmark block: the uncalibrated lab.
# Frames: map (REP 105); lengths m, angles rad, speeds m/s (agv_common.config; run_experiment --check).
scenario: imperfect_lab
duration_s: 47.0          # start delay + 31.4 s of leader motion + about 10 s to settle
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
  - id: 2
    moving: true
    initial_pose: {x: 0.9, y: 1.5, theta: 0.0}
    trajectory:
      - {type: line, start: {x: 0.9, y: 1.5, theta: 0.0}, end: {x: 3.1, y: 1.5, theta: 0.0}, v_m_s: 0.07}
  - id: 5
    moving: true
    initial_pose: {x: 2.0, y: 0.4, theta: 1.5707963267948966}
    trajectory:
      - {type: line, start: {x: 2.0, y: 0.4, theta: 1.5707963267948966}, end: {x: 2.0, y: 2.6, theta: 1.5707963267948966}, v_m_s: 0.07}

static_obstacles: []

imperfections:            # agv_sim.imperfections (README "An imperfect lab"); absent = a perfect lab
  enabled: true
  seed: 17                # every draw is seeded by (seed, robot or landmark id, kind)
  camera_info: robot_yaml # camera_info carries robot.yaml's K and D (robot_yaml) or the true ones (true)
  motion_blur_exposure_s: 0.01   # horizontal blur of |yaw rate| * fx * 10 ms while turning
  spreads:                # standard deviations of the per-robot (per-landmark) draws
    distortion_mean: [-0.05, 0.03, 0.0, 0.0, 0.0]      # plumb_bob k1 k2 p1 p2 k3 of the lenses
    distortion_std: [0.02, 0.02, 0.0005, 0.0005, 0.0]
    focal_std_frac: 0.01          # fx, fy off by 1 %
    principal_point_std_px: 3.0   # cx, cy
    mount_xyz_std_m: 0.003        # camera optical centre on the platform
    mount_rpy_std_rad: 0.01       # camera rotation on the platform (0.57 deg)
    marker_xyz_std_m: 0.002       # printed markers on their faces
    marker_rpy_std_rad: 0.0175    # ... (1 deg)
    landmark_xyz_std_m: 0.01      # diamonds against this file's landmark block
    landmark_yaw_std_rad: 0.0175
    wheel_radius_std_frac: 0.005  # per wheel, on top of agv_sim's sim.yaml drive errors
    wheel_separation_std_frac: 0.01
    servo_zero_std_rad: 0.02      # 1.15 deg
