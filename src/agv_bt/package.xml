<?xml version="1.0"?>
<package format="3">
  <name>agv_bt</name>
  <version>0.1.0</version>
  <description>Perception behaviour tree (py_trees) deciding where the rotating camera looks, with the platform PID (SPEC Secs. 8, 11).</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <build_depend>dynamic_reconfigure</build_depend>   <!-- cfg/*.cfg -->
  <build_depend>agv_common</build_depend>            <!-- cfg/*.cfg import the schema (agv_bt.params) -->
  <build_depend>agv_apf_control</build_depend>       <!-- ... which imports its tracker parameters -->
  <build_depend>python3-yaml</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_apf_control</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>dynamic_reconfigure</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend version_gte="2.2.3">agv_ws_py_trees_pip</exec_depend>   <!-- py_trees 2.x API; rosdep/agv_ws.yaml -->
  <test_depend>rostest</test_depend>
  <test_depend>agv_description</test_depend>   <!-- robot.yaml and the scenarios in the rostests -->
  <test_depend>python3-pytest</test_depend>
</package>
