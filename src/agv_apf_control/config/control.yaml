# Private parameters of agv_apf_control/control_node (SPEC Secs. 9-10), loaded inside the <node>
# tag, so every top-level key is ~key. Units in the key names; every value must be > 0 unless
# noted. Tuned on the closed-loop kinematic run of paper_experiment (test_apf_scenario.py, bench).
k1: 0.25                 # Eq. 60: v gain on the forward error E_x, 1/s (paper's value lost; ours)
k2: 50.0                 # Eq. 61: omega gain on v_d E_y, 1/m^2 (lateral stiffness k2 v_d^2 = 0.125 1/s^2 at v_d 0.05 m/s)
k3: 0.5                  # Eq. 61: omega gain on the heading error E_theta, 1/s
r_m: 0.45                # Eq. 50: centre distance of two robots where V becomes infinite, m (0.2 m bodies + margin)
R_m: 1.0                 # Eq. 50: activation radius between two robots, V = 0 beyond it, m
apf_gain: 0.02           # scale of the potential, gain * V, dimensionless (1 = Eq. 52 as written; the paper's
                         # scale was lost). 0.1 and more lock robots 1 and 2 in front of each other (README)
max_slope_per_m: 1.0     # saturation of |gain dV/dl| near l = r (SPEC Sec. 9), 1/m; also the push inside r.
                         # Low on purpose: 50 drove the robots at full speed near r and, with 0.6 s of drive
                         # lag + command delay, chattered into r (README, bench 'latency')
max_position_error_m: 0.5  # beyond the paper: |p| of Eq. 54 limited to this before the APF is subtracted, m;
                         # must stay below max_slope_per_m so the saturated APF always wins near r
# Velocity limits of the scaling (SPEC Sec. 10; one factor for all, so omega/v is kept). Absent = the
# robot's drive.max_v_m_s / max_omega_rad_s / max_wheel_speed_m_s from the namespace param `robot`
# (robot.yaml: 0.25 m/s, 1.5 rad/s, 0.40 m/s per wheel). Uncomment to override (> 0):
# max_v_m_s: 0.25        # |v| limit, m/s
# max_omega_rad_s: 1.5   # |omega| limit, rad/s
# max_wheel_speed_m_s: 0.40  # |v| + |omega| L/2 limit (each wheel's rim speed), m/s
rate_hz: 20.0            # control loop, cmd_vel, virtual_robot/pose and control/state rate, Hz
odom_timeout_s: 0.5      # ekf/odom older than this (or NaN) -> zero cmd_vel, s
obstacle_memory_s: 6.0   # a robot stays an obstacle this long after its last report, s (camera looks away 5 s)
perception: paper         # where other robots' positions come from: paper = this robot's own camera only
                         # (aruco/devices; no /robotM/ekf/odom is subscribed at all) | network (their
                         # /robotM/ekf/odom, beyond the paper) | both (the two fused). Default paper (issue 22).
log_throttle_s: 2.0      # period of repeated warnings (stale odom, rejected detections), s
# Beyond the paper, the kinematic simulation's obstacle model (simulation.py, bench): a robot's last
# report (vision memory, or its last network report when the WiFi drops out) is as old as the
# report, and the robot may have driven on since. r_m and R_m of such a robot grow by
# stale_growth_m_s * max(0, age - stale_grace_s), capped at stale_growth_max_m: a bound on where it
# can be (reachable set). Robots the scenario declares static never grow. README "Stale obstacles".
# The control node tracks instead (robot_tracker, below); it uses stale_growth_max_m as its cap.
stale_growth_m_s: 0.25   # m/s, >= 0 (0 = the paper's obstacle): the robots' drive.max_v_m_s (robot.yaml) -
                         # no robot can have moved farther than max_v x age since its report
stale_grace_s: 0.5       # s, >= 0: reports younger than this are used as they are (network odometry
                         # ~45 Hz, vision ~15 Hz, plus latency: fresh reports are well below 0.5 s)
stale_growth_max_m: 1.0  # m, >= 0: largest margin (reached 4.5 s after the last report)
# Beyond the paper (robot_tracker): every other robot is a constant-velocity Kalman filter in map,
# fed by its measurements (camera: detection composed with this robot's EKF pose, both covariances;
# network: its own EKF estimate). The controller uses the predicted position, and r_m and R_m grow by
# tracker_n_sigma x its position std (capped at stale_growth_max_m). Speed bound: max_v_m_s; a
# moving robot unmeasured for obstacle_memory_s is forgotten; robots the scenario declares static never
# grow and are never forgotten (they cannot move).
tracker_accel_sigma_m_s2: 0.3  # m/s^2, > 0: white-noise acceleration of a moving robot (its start/stop
                         # and turns; the drive accelerates at well under 1 m/s^2)
tracker_n_sigma: 2.0     # > 0: margin in position stds (2: ~86 % of a 2-D Gaussian inside)
tracker_min_sigma_m: 0.01  # m, > 0: floor of a measurement's position std (a zero covariance is no information)
# Beyond the paper (issue 15): the way out of the APF's local minima (two robots face to face, a
# robot behind a static robot on its path). README "Avoidance" (method, comparison, safety).
avoidance: vortex_yield  # paper (Eqs. 50-52 alone) | vortex (rotational term of every obstacle inside R,
                         # always) | stall (the same term, only after stall_time_s held back) | yield (the
                         # virtual robot slows while its robot lags) | vortex_yield | stall_yield (both).
                         # Default vortex_yield (README "Avoidance": random benchmark, whole-stack runs)
vortex_ratio: 1.0        # rotational term / radial term of each obstacle (the gradient turned by 90 deg), > 0
vortex_fade_m: 0.1       # the rotational terms fade linearly to 0 as the robot comes this close to r of any
                         # obstacle (there the field is the paper's, which keeps it outside r), m
roundabout_bias_m: 0.1   # vortex*: two robots turn about each other in the sense of their relative motion's angular
                         # momentum (both compute the same), clockwise only if it misses by more than this on that
                         # side, else counter-clockwise (head-on: each passes on its right), m
prefer_right_deg: 20.0   # passing side of a static obstacle, chosen when it enters R: the right (counter-clockwise
                         # about it) unless it is more than this far right of the direction to the leader, deg, [0, 90)
approach_rate_per_s: 1.0 # every avoidance: the speed towards any obstacle inside R is limited to this x its
                         # clearance l - r (the clearance can at most decay exponentially: never below r), 1/s;
                         # 0 = off (the paper's controller: avoidance paper with 0 is the paper's field exactly)
yield_start_m: 0.1       # *_yield only: the virtual robot's clock slows once its robot is this far from it, m
yield_full_m: 0.4        # ... linearly down to yield_min_rate at this distance and beyond (> yield_start_m), m
yield_min_rate: 0.2      # ... its slowest rate, (0, 1]; never 0: v_d = 0 cannot correct a lateral error (Eq. 61)
yield_max_rate: 2.0      # ... catch-up, >= 1 (1 = none): while its clock is behind the common clock (it yielded) and
                         # its robot is less than yield_start_m behind it, the clock runs faster, up to this rate
                         # with the robot on or ahead of it (never past the common clock, never v_d > max_v)
goal_release_m: 0.3      # every avoidance but paper, once the virtual robot has ended: the APF of every obstacle
                         # fades linearly to 0 within this distance of the goal (Ge & Cui 2000; the goal is
                         # clear, else the field's equilibrium sits beside it; the approach limit keeps r), m
posture_gamma: 0.5       # ... and the ended leader's pose is reached with posture_law (Aicardi et al. 1995: it
                         # corrects a lateral error, Eq. 61 with v_d = 0 cannot): gain on the distance e, 1/s
                         # (v = gamma e cos(alpha), de/dt = -gamma e cos^2(alpha); at
                         # k1 = 0.25 a robot 0.3 m past its goal needed > 7 s to come within 5 cm)
posture_k_alpha: 0.5     # ... its gain on alpha, 1/s
posture_h: 1.0           # ... posture_law's weight of theta (approach along the goal heading), dimensionless
posture_hold_m: 0.02     # ... within this of the goal Eqs. 60-61 hold the pose (left again beyond twice this), m
lateral_speed_floor_m_s: 0.03  # every avoidance but paper: Eq. 61's lateral term k2 v_d E_y uses at least this speed
                         # (a yielding leader's small v_d leaves a robot the APF pushes sideways unable to turn), m/s
wall_clearance_m: 0.25   # every avoidance but paper: the approach limit's r of each arena wall, robot centre to
                         # wall (body radius 0.20 m + 5 cm), m
wall_range_m: 0.5        # ... its R (> wall_clearance_m); closer than this to a wall the APF's push into the wall
                         # is removed in proportion, fully at wall_clearance_m, m
stall_speed_m_s: 0.02    # stall, vortex*: held back = moved less than this x stall_time_s in stall_time_s (wriggling
                         # on the spot counts), obstacles inside R, leader > 5 cm away, m/s
stall_time_s: 3.0        # stall, vortex*: held back this long turns the rotational terms on until R is clear
                         # (stall) or flips every passing side (vortex*), s
