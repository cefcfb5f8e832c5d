# Private parameters of ekf_node (~key), loaded inside its <node> tag (SPEC Sec. 7).
# Wheel radius, separation, ticks per revolution and the wheel speed limit come from the robot's
# hardware parameter `robot` (agv_description/config/robot.yaml), not from here.
# State order everywhere: [x, y, theta, v, omega] in m, m, rad, m/s, rad/s (Eq. 24).

# Where the first estimate comes from:
#   scenario: the robot's initial_pose in /scenario (the lab's marked start spot; a prior, not
#             ground truth) with initial_std below; the filter runs from the first wheel_ticks.
#   landmark: the first landmark fix that passes the input checks, with its own covariance;
#             nothing is published on ekf/odom (and no map->odom TF) before it.
init_from: scenario

# 1-sigma of the initial state for init_from: scenario [m, m, rad, m/s, rad/s]. The x, y, theta
# part must cover how far the robot may stand from its marked spot, or the gate below would
# reject the first landmark fixes. v and omega are also used for init_from: landmark and set_pose.
initial_std: [0.10, 0.10, 0.10, 0.10, 0.10]

# Process noise as a spectral density: Q = diag(process_noise_density) * dt (Eqs. 30-33).
# Units: m^2/s, m^2/s, rad^2/s, (m/s)^2/s, (rad/s)^2/s. The x, y, theta terms cover wheel slip and
# the Euler step; the v, omega terms how fast the speeds may change between two encoder readings
# (large: the encoders measure them 50 times a second, so the filter follows them closely).
process_noise_density: [1.0e-5, 1.0e-5, 4.0e-5, 0.05, 0.5]

# 1-sigma of the encoder measurement z = [v, omega] (R_encoder, Eq. 43) [m/s, rad/s]. Small: tick
# quantisation (about 0.5 mm/s and 5 mrad/s at 50 Hz) does not accumulate since the counters are
# cumulative; slip and wheel-size errors act on the pose and are in process_noise_density instead.
encoder_std: [0.001, 0.005]

# Landmark measurement noise R_landmark (Eqs. 46-47):
#   message: use the covariance sent with each observation (it must be symmetric positive definite)
#   param:   use diag(landmark_std^2) for every observation
landmark_covariance: message
landmark_std: [0.02, 0.02, 0.02]   # [m, m, rad], used when landmark_covariance is param
# Factor on the covariance sent with each observation (landmark_covariance: message), > 0.
# 1 trusts agv_aruco's covariance model as it is; > 1 inflates it if the fixes prove noisier.
landmark_covariance_scale: 1.0

# Mahalanobis gate of a landmark update: reject when y' S^-1 y exceeds this value. 16.266 is the
# chi-square 99.9% quantile for 3 degrees of freedom (SPEC Sec. 7). Must be > 0.
gate_chi2: 16.266

# Gate lock-out recovery (agv_ekf/recovery.py). One wrong fix accepted while P was large, or a
# drift, can leave the filter wrong AND confident; the gate then rejects every correct fix for
# good. When at least recovery_min_fixes gated-out fixes of at least recovery_min_landmarks
# different landmarks (no fix accepted in between), all within recovery_window_s (s) and spread over at least recovery_min_span_s (s),
# agree with the newest of them, the pose is re-initialised from their consensus with the
# covariance of one fix (logged as a warning, counted as landmark_recovered). At 15 Hz, 8 fixes
# over >= 0.5 s: a single outlier, or a burst of wrong fixes from one frame's processing, cannot
# do it, and a locked-out robot recovers in about a second of seeing a landmark.
recovery_min_fixes: 8        # integer >= 2
# Fixes of one landmark made with one wrong platform angle agree with each other and would
# re-initialise the heading wrong (issue 20: 139 deg); fixes of two landmarks agree only when the
# angle is right. 2 means a robot that sees a single landmark cannot recover (it stays gated).
recovery_min_landmarks: 2    # integer >= 1
recovery_window_s: 3.0       # s, > 0
recovery_min_span_s: 0.5     # s, >= 0 and < recovery_window_s
# Agreement of two fixes (the newest and one carried to its stamp by the encoder motion):
# squared Mahalanobis distance of their difference with covariance R_i + R_newest, 3 DOF.
# 16.266 (chi-square 99.9 %) would be right for honest covariances; agv_aruco's are about 3x
# too small (pose NEES ~14 instead of 3, README benchmark), hence 3 x 16.266. A 15 deg / 30 cm
# disagreement with the filter is a distance of ~1e4, far beyond either value.
recovery_consensus_chi2: 48.8
# The one exception to recovery_min_landmarks: fixes of a single landmark may re-initialise the
# pose when the platform angle of every one of them is confirmed by the servo feedback
# (platform/joint_states from joint_states_publishers only, no other publisher on the topic within
# history_s, and the platform still: every reading within servo_confirm_window_s (s) of the image
# stamp, on both sides, within servo_confirm_tolerance_rad (rad) of the others). A robot that
# sees one landmark then still recovers; a forged or moving angle cannot turn its heading.
recovery_servo_confirmed: true     # true | false (false: always recovery_min_landmarks)
servo_confirm_window_s: 0.1        # s, > 0 (the servo feedback comes at 50 Hz: 5 readings each side)
servo_confirm_tolerance_rad: 0.006 # rad, > 0 (two raw steps of the AX-12A, 0.0051 rad each)
# Heading cap of a recovery: the re-initialised heading never lies outside the interval of the
# agreeing fixes' headings, and fixes whose headings span more than this (rad) do not agree on a
# heading: no recovery. 0.1 rad is ~25 sigma of a fix's heading noise (0.004 rad).
recovery_max_heading_spread_rad: 0.1   # rad, > 0

# Who may publish the robot's sensor data (caller ids, the ROS node names; relative names are in
# the robot's namespace; [] = any publisher). ROS 1 lets any node publish on any topic; readings
# of another publisher are refused and counted (ticks_rejected_wrong_source,
# joint_states_rejected_wrong_source, landmark_rejected_wrong_source). robot.launch sets them for
# the simulator ([hardware]), the platform bridge ([serial_node]) and the vision ([aruco]); a real
# robot's base driver is the lab's (drivers_launch).
wheel_ticks_publishers: []
joint_states_publishers: []
landmarks_publishers: []

# Out-of-sequence measurements: how much history is kept (s). A landmark stamped up to this long
# before the newest measurement is inserted at its stamp and every later update is re-applied;
# an older one is dropped and counted. Landmarks arrive 20-100 ms late, so 1 s is plenty.
history_s: 1.0

# A tick step larger than tick_jump_margin * max_wheel_speed_m_s * dt (in ticks) plus
# tick_jump_slack_ticks is impossible for the wheel: rejected and counted, and the counter
# reference restarts at the new reading (a glitch costs two rejected intervals, a counter reset one).
# The same margin and slack bound the acceleration a step implies: a wheel's step may differ from
# what its previous interval's speed predicts by at most tick_jump_margin * max_wheel_accel_m_s2
# (robot.yaml) * (time between the two intervals' centres) * dt (in ticks) + tick_jump_slack_ticks
# + 2 * tick_stamp_jitter_s * previous speed (ticks/s); beyond, the reading is refused and counted
# (ticks_rejected_accel; agv_ekf/encoders.py: a single glitch costs one reading, not its motion).
tick_jump_margin: 1.5
tick_jump_slack_ticks: 4
# How far (s) a wheel_ticks stamp may be off the instant its counts were read (>= 0): 0 for the
# simulator (exact stamps); a base driver stamping in a Python read loop on a loaded computer is
# off by up to half a period (10 ms at 50 Hz, seen in this package's rostest). At the robot's
# 0.25 m/s this admits ~90 ticks (5 mm) of deviation per reading; at rest 13 ticks.
tick_stamp_jitter_s: 0.01

# Smallest variance (units^2) the covariance may have on its diagonal after an update; below it
# the covariance is repaired (eigenvalues floored) and the repair counted.
min_variance: 1.0e-12

# Covariance of ekf/odom for the dimensions the filter does not estimate (z, roll, pitch and the
# twist's y, z, roll, pitch), units^2. Large means "unknown" to consumers (robot_localization style).
unobserved_variance: 1.0e+6

# Frames (REP 105) are agv_common's keys, taken by every robot node: ~map_frame (default map),
# ~odom_frame (robotN/odom), ~base_frame (robotN/base_link); set them here or in the launch file.

# Period of the diagnostics message on /diagnostics (s), and of repeated warnings (s).
diagnostics_period_s: 1.0
log_throttle_s: 5.0
