<?xml version="1.0"?>
<package format="3">
  <name>agv_description</name>
  <version>0.1.0</version>
  <description>The AGV's description: URDF, the hardware file robot.yaml (drive, camera, device, servo), and the
    launch file that publishes a robot's TF tree under its prefix. Every package that needs the robot's geometry
    reads it from here.</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_common</exec_depend>
  <exec_depend version_gte="1.15.2">robot_state_publisher</exec_depend>   <!-- its tf_prefix parameter -->
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
