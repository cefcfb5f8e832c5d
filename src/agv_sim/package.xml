<?xml version="1.0"?>
<package format="3">
  <name>agv_sim</name>
  <version>0.1.0</version>
  <description>Simulator of the AGVs' hardware and the lab: per-robot hardware nodes (drive, encoders, AX-12A servo, camera rendering) and a world node (OptiTrack ground truth, /clock).</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>agv_description</exec_depend>   <!-- hardware.launch loads its robot.yaml; the rostests its scenarios -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend version_gte="4.7">agv_ws_opencv_pip</exec_depend>   <!-- cv2.aruco ArucoDetector API; rosdep/agv_ws.yaml -->
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
