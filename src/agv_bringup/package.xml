<?xml version="1.0"?>
<package format="3">
  <name>agv_bringup</name>
  <version>0.1.0</version>
  <description>Robot description, scenario and robot configuration, launch files, evaluation and report of the multi-AGV experiment.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>agv_sim</exec_depend>
  <exec_depend>agv_aruco</exec_depend>
  <exec_depend>agv_ekf</exec_depend>
  <exec_depend>agv_apf_control</exec_depend>
  <exec_depend>agv_bt</exec_depend>
  <exec_depend>rotating_platform_arduino</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend version_gte="1.15.2">robot_state_publisher</exec_depend>   <!-- its tf_prefix parameter -->
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>   <!-- /diagnostics of start, driver_watchdog, base_adapter -->
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <exec_depend version_gte="4.7">agv_ws_opencv_pip</exec_depend>   <!-- cv2.aruco ArucoDetector API; rosdep/agv_ws.yaml -->
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>camera_calibration</test_depend>   <!-- its calibrator on the renderer's checkerboard (docs/CALIBRATION.md step 2) -->
</package>
