<?xml version="1.0"?>
<package format="3">
  <name>rotating_platform_arduino</name>
  <version>0.1.0</version>
  <description>Arduino Mega firmware for the rotating platform's Dynamixel AX-12A over rosserial, a rosserial-protocol host bridge and a simavr hardware-in-the-loop harness.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslib</exec_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
