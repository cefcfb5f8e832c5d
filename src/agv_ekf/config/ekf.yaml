# Private parameters of ekf_node (~key), loaded inside its <node> tag (SPEC Sec. 7).
# Wheel radius, separation, ticks per revolution and the wheel speed limit come from the robot's
# hardware parameter `robot` (agv_bringup/config/robot.yaml), not from here.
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

# Out-of-sequence measurements: how much history is kept (s). A landmark stamped up to this long
# before the newest measurement is inserted at its stamp and every later update is re-applied;
# an older one is dropped and counted. Landmarks arrive 20-100 ms late, so 1 s is plenty.
history_s: 1.0

# A tick step larger than tick_jump_margin * max_wheel_speed_m_s * dt (in ticks) plus
# tick_jump_slack_ticks is impossible for the wheel: rejected and counted, and the counter
# reference restarts at the new reading (a glitch costs two rejected intervals, a counter reset one).
tick_jump_margin: 1.5
tick_jump_slack_ticks: 4

# Smallest variance (units^2) the covariance may have on its diagonal after an update; below it
# the covariance is repaired (eigenvalues floored) and the repair counted.
min_variance: 1.0e-12

# Covariance of ekf/odom for the dimensions the filter does not estimate (z, roll, pitch and the
# twist's y, z, roll, pitch), units^2. Large means "unknown" to consumers (robot_localization style).
unobserved_variance: 1.0e+6

# Frame of the fused pose (REP 105). The robot's frames are <robot name>/odom and
# <robot name>/base_link, the robot name coming from the namespace parameter robot_id.
map_frame: map

# Period of the diagnostics message on /diagnostics (s), and of repeated warnings (s).
diagnostics_period_s: 1.0
log_throttle_s: 5.0
