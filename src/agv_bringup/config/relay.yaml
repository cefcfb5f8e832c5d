# Private parameters of agv_bringup/platform_joint_relay: platform/angle (std_msgs/Float32, rad)
# -> joint_states (sensor_msgs/JointState) for robot_state_publisher.
joint_name: platform_joint   # the URDF's revolute joint of the platform (INTERFACES.md)
log_throttle_s: 5.0          # period of repeated warnings about rejected angles, s
limit_margin_rad: 0.05       # angles beyond the URDF joint limits by more than this are rejected, rad
                             # (the servo's feedback is quantized to 0.005 rad and may overshoot a little)
