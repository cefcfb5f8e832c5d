<?xml version="1.0"?>
<package format="3">
  <name>agv_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the agv_ws contract (docs/INTERFACES.md): wheel ticks, ArUco device
    detections, landmark observations and the tracking controller's state.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
</package>
