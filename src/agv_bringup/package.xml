<?xml version="1.0"?>
<package format="3">
  <name>agv_bringup</name>
  <version>0.1.0</version>
  <description>The robot-side bringup: robot.launch (every node of one robot, simulated or real), the real
    robot's driver includes, driver watchdog and base adapter, and the operator's start/stop tools. What a
    robot runs; the lab PC's experiment runner, evaluation, rviz and calibration tools are agv_lab's.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>agv_description</exec_depend>   <!-- robot.yaml, description.launch, the scenarios -->
  <exec_depend>agv_sim</exec_depend>           <!-- robot.launch sim:=true -->
  <exec_depend>agv_aruco</exec_depend>
  <exec_depend>agv_ekf</exec_depend>
  <exec_depend>agv_apf_control</exec_depend>
  <exec_depend>agv_bt</exec_depend>
  <exec_depend>rotating_platform_arduino</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>   <!-- /diagnostics of start, driver_watchdog, base_adapter -->
  <exec_depend>diagnostic_msgs</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
</package>
