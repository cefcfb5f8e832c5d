# Private parameters of agv_bringup/base_adapter: a lab's ROS base driver -> wheel_ticks
# (agv_msgs/WheelTicks, the EKF's input; INTERFACES.md "Base driver contract"). Wheel radius,
# separation and ticks per revolution come from the robot's `robot` parameter (robot.yaml).
input: joint_state           # joint_state: sensor_msgs/JointState on base/joint_states (wheel positions, rad)
                             # odometry: nav_msgs/Odometry on base/odom (body twist integrated with the wheel geometry)
left_joint: left_wheel_joint     # joint_state input: name of the left wheel's joint
right_joint: right_wheel_joint   # joint_state input: name of the right wheel's joint
max_gap_s: 0.5               # odometry input: a silence longer than this (s) is not integrated (no invented motion)
                             # (either input: silent this long = stale, WARN on /diagnostics)
log_throttle_s: 5.0          # period of repeated warnings about rejected input, s
