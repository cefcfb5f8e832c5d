<?xml version="1.0"?>
<package format="3">
  <name>agv_common</name>
  <version>0.1.0</version>
  <description>ROS-free shared library of agv_ws: angles, transforms, the scenario and robot YAML schema, and the geometry of the rotating ArUco device and the diamond landmarks.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend version_gte="4.7">agv_ws_opencv_pip</exec_depend>   <!-- cv2.aruco ArucoDetector API; rosdep/agv_ws.yaml -->
  <test_depend>roslaunch</test_depend>   <!-- launch_check and its test run the roslaunch command line -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
