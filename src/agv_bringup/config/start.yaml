# Private parameters of `rosrun agv_bringup start` (node start_tool): waits until every scenario
# robot's ekf/odom is alive and localized, then publishes /experiment/start (std_msgs/Time, latched).
max_age_s: 1.0               # ekf/odom older than this (s, ROS clock) does not count as alive; the EKF publishes 50 Hz
max_position_std_m: 0.05     # localized: 1-sigma of x and y from the pose covariance at most this, m
                             # (init_from: scenario starts at 0.10 m: the robot must have seen a landmark)
max_yaw_std_rad: 0.05        # localized: 1-sigma of yaw at most this, rad (about 3 deg)
lead_s: 2.0                  # the start time published is this long after the moment the team is ready, s
                             # (the virtual leaders leave then: every controller has received it by then)
timeout_s: 0.0               # give up (exit 1) when the team is not ready within this long, s; 0 = wait forever
status_period_s: 2.0         # print who is not ready every this many wall-clock s
