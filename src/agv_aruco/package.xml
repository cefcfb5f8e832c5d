<?xml version="1.0"?>
<package format="3">
  <name>agv_aruco</name>
  <version>0.1.0</version>
  <description>ArUco vision: relative poses of other robots' rotating devices and the robot's global pose from ChArUco diamond landmarks (SPEC Secs. 3-6).</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend version_gte="4.7">agv_ws_opencv_pip</exec_depend>   <!-- cv2.aruco ArucoDetector API; rosdep/agv_ws.yaml -->
  <test_depend>rostest</test_depend>
  <test_depend>agv_description</test_depend>   <!-- robot.yaml and the scenarios in the rostests -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>agv_sim</test_depend>
</package>
