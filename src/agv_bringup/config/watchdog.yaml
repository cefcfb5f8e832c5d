# Private parameters of agv_bringup/driver_watchdog (robot.launch with sim:=false): the driver
# topics a real robot needs; each one silent for timeout_s gets an error naming it on /rosout.
topics:                      # relative to the robot's namespace /robotN (INTERFACES.md)
  - camera/color/image_raw       # camera driver (camera:=realsense|usb_cam or the lab's drivers_launch)
  - camera/color/camera_info     # camera driver
  - wheel_ticks                  # base driver, or agv_bringup/base_adapter (base:=joint_state|odometry)
  - platform/joint_states        # platform firmware through the rosserial bridge
timeout_s: 5.0               # a topic silent this long after launch (or after its last message) is reported, s
                             # (on /rosout and as ERROR naming it on /diagnostics)
repeat_s: 30.0               # the error is repeated this often while the topic stays silent, s
