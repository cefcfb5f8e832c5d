<?xml version="1.0"?>
<package format="3">
  <name>agv_ekf</name>
  <version>0.1.0</version>
  <description>EKF fusing wheel encoders and landmark poses, with the TF map -> odom -> base_link (SPEC Sec. 7).</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <build_depend>dynamic_reconfigure</build_depend>   <!-- cfg/Ekf.cfg -->
  <build_depend>agv_common</build_depend>            <!-- cfg/Ekf.cfg imports the schema -->
  <build_depend>python3-yaml</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-filterpy-pip</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>agv_description</test_depend>   <!-- robot.yaml and the scenarios in the rostests -->
  <test_depend>python3-pytest</test_depend>
</package>
