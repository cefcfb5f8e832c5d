# Perception behaviour tree of one robot (agv_bt, SPEC Secs. 8 and 11; paper Secs. 2 and 6.1).
# Loaded inside the bt node's <node> tag, so every top-level key is a private parameter (~key).
# Times in s, angles in rad, rates in Hz. Validated at start-up by agv_bt.params.BtParams.
# The servo range and the camera mount come from the robot's hardware (~robot, robot.yaml), the
# landmark map from /scenario: neither is repeated here.

tick_rate_hz: 10.0            # tree ticks and platform/goal_angle messages per second (contract: 10-20 Hz); default 10
landmarks_duration_s: 5.0     # "Look towards Landmarks" holds this long, then SUCCESS (paper: 5 s)
straight_duration_s: 5.0      # "Look straight" holds theta_p = 0 this long, then SUCCESS (paper: 5 s)
track_duration_s: 5.0         # "Look towards Closest Robot" returns SUCCESS after this long (chosen, SPEC Sec. 11: 5 s)
robot_lost_timeout_s: 1.0     # the tracked robot not seen for longer than this is lost: the tracking returns
                              # FAILURE and forgets it (chosen, SPEC Sec. 11: 1 s); > 0
detection_memory_s: 10.0      # "Robot Detected = 1" while another robot was seen within this long and not lost since
                              # (one cycle: robots seen while looking straight or at the wall count at the next
                              # decision); >= robot_lost_timeout_s
reacquire_timeout_s: 2.0      # a remembered robot out of view: the tracking first turns to where it was seen (its map
                              # position from the EKF pose) and fails if it is not seen again within this long; > 0
track_switching: false        # target_policy risk: true = after track_switch_dwell_s on its target (s, > 0) the
track_switch_dwell_s: 1.5     # tracking switches to another remembered robot whose risk score is track_switch_margin_m
track_switch_margin_m: 0.2    # higher (m, >= 0; a second threat gone stale meanwhile: six_robots' robot 11 held robot 7
                              # for 5 s while robot 3 came within R unseen). Off: in the kinematic suite it left
                              # six_robots' robots 0.66-0.77 m off their leaders at the end (0.01-0.07 m without) and
                              # one 0.438 m from a static robot (docs/BENCHMARKS.md "Paper mode")
reacquire:                    # target_policy risk: turn to the tree's tracker's prediction of that robot instead and
                              # sweep across its uncertainty (a robot that turned while unseen is off its constant-
                              # velocity prediction: head_on, 0.4 m at 0.7 m after a 3 s landmark phase, out of view)
  n_sigma: 2.0                # sweep half-width: the angle this many position stds subtend at the predicted distance
  sweep_max_rad: 1.0          # at most this either side of the prediction, rad, in [0, pi]; 0 = no sweep
  sweep_rate_rad_s: 2.0       # platform speed along the sweep (0 -> +A -> -A -> 0: 2 s at the largest A), rad/s, > 0

# Where the camera looks when a robot matters (beyond the paper, issue 22; agv_bt.risk, README "Risk").
target_policy: risk           # risk: "Look towards Closest Robot" tracks the remembered robot of the highest risk score
                              # and the landmark phase's length follows need | closest: the paper's rule (nearest
                              # remembered robot, landmark phase landmarks_duration_s). Default risk
landmarks_min_duration_s: 2.0 # risk: the landmark phase holds at least this long on the landmark (see
                              # landmark_on_target_rad; a fix or two per landmark), then ends
                              # once the EKF is good enough or a robot's risk is high; <= landmarks_duration_s
landmark_sigma_m: 0.01        # risk: the landmark phase ends when the EKF's largest position std is at most this, m; > 0
landmark_on_target_rad: 0.05  # risk: the minimum above counts from the first tick the measured platform angle is this
                              # close to the landmark's goal (the slew there is not time on the landmark), rad; > 0
risk_horizon_s: 8.0           # risk: closest approach looked for within this horizon, s (a head-on pair closes
                              # 0.1 m/s: 0.8 m in 8 s, about R); > 0
risk_step_s: 0.5              # risk: sampling of the horizon, s; > 0
risk_n_sigma: 2.0             # risk: the target's position stds taken off its predicted distance; > 0
risk_reach_m: 1.0             # risk: score = risk_reach_m - min predicted clearance + staleness; the control's R_m, m; > 0
risk_staleness_m_per_s: 0.1   # risk: score added per s the target has gone unseen, m/s; >= 0
risk_yield_m: 0.5             # risk: the landmark phase yields (after its minimum) when a remembered robot's score
                              # reaches this, m (0.5: predicted to come 0.5 m inside R, or long unseen); > 0
tracker_accel_sigma_m_s2: 0.3 # risk: the tree's own Kalman filter per seen robot (agv_apf_control.robot_tracker),
                              # white-noise acceleration, m/s^2 (as control.yaml); speed bound: robot drive.max_v_m_s

search:                       # risk: looking for robots not seen yet (agv_bt.search, README "Search"). Per map-bearing
                              # sector around the robot, when the camera last swept it; a sector where an unseen robot
                              # could be near is scored like a tracked robot (agv_bt.risk) and competes with them
  enabled: true               # true: the Fallback's first branch "Unseen Sector at Risk -> Look towards Unseen Sector"
                              # (risk policy only; closest is always the paper's tree); default true
  sectors: 12                 # sectors around the robot (30 deg each); each must fit in the camera's usable view
                              # (2 x (27.5 deg - fov_margin)); integer >= 4; default 12
  detection_range_m: 2.5      # a device nearer than this in a swept sector is detected (agv_aruco README "At range":
                              # device detection rate 1.00 up to 2.5 m, 0.80 at 2.5-3 m), m; > 0; default 2.5
  unknown_speed_m_s: 0.1      # an unseen robot may approach this fast since its sector's sweep (the scenarios' leaders
                              # drive 0.05-0.07 m/s; one approaching faster is found later), m/s; > 0; default 0.1
  dwell_s: 0.2                # a sector counts as swept after this long wholly in view (3 images at 15 Hz; a 3 rad/s
                              # slew keeps a sector in view < 0.1 s, so slews do not count), s; > 0; default 0.2
  fov_margin_rad: 0.05        # the camera's half view (atan(cx / fx), 27.5 deg) less this on each side counts as in
                              # view (the measured platform angle lags the image by its latency), rad; >= 0
  max_duration_s: 3.0         # the search ends after this long even if sectors are still at risk (then the cycle
                              # returns to the landmarks), s; > 0; default 3

# Choosing the landmark to look at (SPEC Sec. 11: reachable inside the servo range, best visible).
# A landmark is a candidate when all four hold; the candidate seen most squarely (least view
# angle) is chosen at the start of the phase and kept while it stays a candidate.
landmark_max_distance_m: 5.0        # camera-to-diamond distance at most this (the diamond stays detectable); default 5
landmark_max_view_angle_rad: 1.05   # angle between the diamond's normal and the line to the camera at most this
                                    # (about 60 deg: flatter views are not detected reliably); in (0, pi/2)
servo_margin_rad: 0.05              # the needed platform angle lies this far inside the servo limits; >= 0
landmark_fit_margin_px: 4.0         # the whole diamond (3 x the scenario's square_length_m) projects at least this far
                                    # inside the image at the aimed angle (robot.yaml's intrinsics): a diamond closer
                                    # than about 0.5 m is cut by the image border and gives no fix; px, >= 0

platform_history_s: 2.0       # how much platform/joint_states history the node keeps to look up theta_p at an image's
                              # stamp (the PID adds its correction to the angle the image was taken at); > 0

pid:                          # platform PID of SPEC Sec. 8 on e = 0 - bearing, run once per new detection.
                              # Tuned on a simulated loop (servo 3 rad/s, camera 15 Hz, 40 ms latency, tick 10 Hz):
                              # a 2 rad step settles within 1 s, overshoot < 0.02 rad (the camera noise); a robot
                              # circling the observer at 0.4 rad/s is followed with a mean lag of 0.015 rad
                              # (0.084 rad with ki = 0) (test_bt_pid.py)
  kp: 0.8                     # proportional gain, rad/rad; in (0, 1]: 1 jumps straight to the target, < 1 approaches
                              # it without overshoot even while the image lags the moving platform
  ki: 1.0                     # integral gain, 1/s: removes the lag when the tracked robot (or the observer) turns
  kd: 0.0                     # derivative gain, s; the servo's speed limit already damps the loop; >= 0
  integral_limit_rad_s: 0.25  # anti-windup: |integral of e dt| is kept below this, rad*s; > 0
  integral_band_rad: 0.1      # anti-windup: integrate only while |e| is below this, rad; > 0 (a larger error is a
                              # slew paced by the servo speed; integrating it overshoots by ki * the wound-up sum)
  max_dt_s: 0.5               # a gap between two detections longer than this restarts the PID (no I or D across it)
