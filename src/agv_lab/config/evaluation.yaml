# Evaluation of a recorded run (scripts/evaluate, scripts/run_experiment; agv_lab.report).
# Robot size comes from robot.yaml (body.radius_m: contact = centre distance < 2 radii), the APF
# radii r, R drawn in the figures from the controller's own parameter file (one value, one place).
sample_dt_s: 0.05          # grid step of the pairwise robot distances, s (truth is 100 Hz; 20 Hz suffices)
figure_dpi: 110            # resolution of the Figure 8 PNGs, dots per inch
apf_params_file: ../../agv_apf_control/config/control.yaml   # relative to this file
apf_r_key: r_m             # key of r (Eq. 50) in that file, m
apf_R_key: R_m             # key of R (Eq. 50) in that file, m
apf_memory_key: obstacle_memory_s  # key of the controller's obstacle memory in that file, s: each of two moving
                           # robots must have detected the other within it before they first come within R (issue 22)
perception:                # issue 7: where the camera looks, judged per robot from bt/active, aruco/landmarks, aruco/devices
  actions:                 # the bt/active names of the tree's actions (agv_bt behaviours; a unit test checks them)
    landmarks: Look towards Landmarks
    tracking: Look towards Closest Robot
    straight: Look straight
  settle_s: 0.5            # images of the first this-many s of a phase are not counted: the platform is still
                           # turning (3 rad/s servo) and one image of latency; measured on two 75 s runs: with 0 the
                           # landmark fraction is 0.92-1.00, with 0.5 s 0.97-1.00 (tracking 0.80-0.98 vs 0.82-1.00), s
  bt_params_file: ../../agv_bt/config/bt.yaml   # relative to this file: the BT's own parameters
  memory_key: detection_memory_s   # key in that file: robots seen this long before a tracking phase are its
                                   # candidate targets (the closest of them is the tracked robot), s
  policy_key: target_policy        # key in that file: closest (the tracked robot is the closest candidate) or risk
                                   # (not recorded: the robot detected in most of the phase's images); absent: closest
stall:                     # issue 14: a moving robot is stalled while, over any window_s, its true position moved less
                           # than min_motion_m (net) with its virtual robot more than leader_distance_m away
  window_s: 10.0           # s
  min_motion_m: 0.02       # m
  leader_distance_m: 0.3   # m
leader_end:                # a virtual robot that yielded may still be on its way when the run ends: the final
                           # tracking error's check then says so (metrics leader_final_speed_m_s, leader_ended)
  window_s: 1.0            # its mean speed over the run's last this-many s, s
  min_speed_m_s: 0.002     # above this it counts as still moving (its path speeds are 0.05-0.2 m/s), m/s
done_criteria:             # "Done when" of issues 8 (moving robots) and 7 (every robot), printed in report.md
  ekf_rmse_xy_m: 0.03      # EKF position RMSE against ground truth at most this, m
  track_final_m: 0.05      # final distance to the virtual robot at most this, m
  min_distance_m: 0.45     # minimum centre distance to any other robot at least this (= APF r), m
  landmark_phase_fix_fraction: 0.8   # issue 7: landmark-phase images with >= 1 diamond observation at least this
                                     # share (measured 0.97-1.00 in two 75 s runs)
  tracking_target_fraction: 0.7      # issue 7: tracking-phase images showing the tracked robot at least this share,
                                     # checked for robots that tracked (measured 0.82-1.00 in two 75 s runs)
  stall_s: 0.0             # issue 14: time a moving robot spent stalled (see `stall`) at most this, s
# A scenario may override a done_criteria bound with its own top-level `done_criteria:` mapping, each
# value with a comment giving the reason (the suite's files override none).
scenario_check:            # run_experiment --check and the runner's check before a run (agv_lab.scenario_check)
  max_robots: 16           # largest team the simulator and the launch generator are run with
  start_margin_m: 0.05     # two robots' start positions at least two body radii plus this apart, m
                           # (the simulator's placement noise is a few cm)
  wall_tolerance_m: 0.01   # a landmark's centre at most this far from an arena edge, m
  normal_tolerance_deg: 5.0   # a landmark's face normal at most this far from the edge's inward normal, deg
  path_step_s: 0.5         # leader paths are checked against the arena every this many s of their motion
