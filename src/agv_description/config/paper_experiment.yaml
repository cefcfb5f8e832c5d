# The paper's Section 8 experiment (SPEC Sec. 12). The paper's own numbers were lost; every value
# below is OUR CHOICE, fixed by the experiment issue so that:
#  - robot 1's straight path passes 0.2 m from static robot 4 (inside r: it must swerve),
#  - robot 2's straight path passes 0.2 m from static robot 3 (each about 16 s after the start),
#  - robots 1 and 2 (paths 0.7 m apart) pass each other inside R at about 30 s.
# Change a value only with the reason written next to it.
# Frames: map (REP 105), x along the landmark wall, y towards it, z up. Lengths m, angles rad.
scenario: paper_experiment
duration_s: 75.0          # simulated run length: start delay + 60 s of tracking + time to settle
start_time_s: 5.0         # the virtual robots leave at this simulated time (the common start signal)
                          # before it the robots stand still and localize on the landmarks

arena:
  x_min: 0.0
  x_max: 4.0
  y_min: 0.0
  y_max: 3.0
  wall_y: 3.0             # the landmark wall (paper: on the +y side)

landmarks:
  dictionary: DICT_5X5_1000
  square_length_m: 0.12   # ChArUco diamond: 3x3 squares (paper), sizes our choice
  marker_length_m: 0.08
  # pose: centre of the diamond in map; normal_yaw: heading of its face normal (into the arena,
  # -pi/2 for the +y wall); the face is upright (image top edge up). marker_ids: in the order
  # OpenCV's diamond detector reports them (SPEC Sec. 2).
  items:
    - {id: 1, marker_ids: [500, 501, 502, 503], x: 0.6, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 2, marker_ids: [504, 505, 506, 507], x: 1.3, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 3, marker_ids: [508, 509, 510, 511], x: 2.0, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 4, marker_ids: [512, 513, 514, 515], x: 2.7, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}
    - {id: 5, marker_ids: [516, 517, 518, 519], x: 3.4, y: 3.0, z: 0.33, normal_yaw: -1.5707963267948966}

robots:
  # initial_pose: where the robot is placed at the start (the lab's marked spot). The simulator
  # adds its placement noise to it for the true pose; estimators may use it as their prior.
  - id: 1
    moving: true
    initial_pose: {x: 0.5, y: 1.2, theta: 0.0}
    trajectory:             # the virtual leader (SPEC Sec. 10): segments run one after another
      - {type: line, start: {x: 0.5, y: 1.2, theta: 0.0}, end: {x: 3.5, y: 1.2, theta: 0.0}, v_m_s: 0.05}
  - id: 2
    moving: true
    initial_pose: {x: 3.5, y: 1.9, theta: 3.141592653589793}
    trajectory:
      - {type: line, start: {x: 3.5, y: 1.9, theta: 3.141592653589793}, end: {x: 0.5, y: 1.9, theta: 3.141592653589793}, v_m_s: 0.05}
  - id: 3
    moving: false
    initial_pose: {x: 2.7, y: 2.1, theta: 3.141592653589793}
  - id: 4
    moving: false
    initial_pose: {x: 1.3, y: 1.0, theta: 0.0}

# Fixed obstacles other than robots: centre (m), r and R of Eq. 50 around it (m).
static_obstacles: []
