<?xml version="1.0"?>
<package format="3">
  <name>agv_lab</name>
  <version>0.1.0</version>
  <description>The lab PC's side of the multi-AGV experiment: master.launch (scenario, rviz, markers, start
    signal, recorder, OptiTrack), the simulated experiment (sim_experiment.launch, run_experiment, run_suite),
    evaluation, figures and report of recorded runs, the calibration tools, the benches. Never installed on
    a robot (agv_bringup is the robot's).</description>
  <maintainer email="agv_ws@example.org">agv_ws maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>python3-setuptools</build_depend>
  <exec_depend>agv_bringup</exec_depend>       <!-- robot.launch of every simulated robot; agv_bringup.ros_node -->
  <exec_depend>agv_common</exec_depend>
  <exec_depend>agv_msgs</exec_depend>
  <exec_depend>agv_description</exec_depend>   <!-- the scenarios, robot.yaml -->
  <exec_depend>agv_sim</exec_depend>           <!-- the simulated world; calibration bench's imperfections -->
  <exec_depend>agv_aruco</exec_depend>         <!-- landmark survey's diamond geometry -->
  <exec_depend>agv_ekf</exec_depend>
  <exec_depend>agv_apf_control</exec_depend>   <!-- scenario_check's virtual robots -->
  <exec_depend>agv_bt</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_updater</exec_depend>   <!-- /diagnostics of the experiment and markers nodes -->
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend version_gte="4.7">agv_ws_opencv_pip</exec_depend>   <!-- cv2.aruco ArucoDetector API; rosdep/agv_ws.yaml -->
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>camera_calibration</test_depend>   <!-- its calibrator on the renderer's checkerboard (docs/CALIBRATION.md step 2) -->
</package>
