<launch>
  <!-- rosbag record of what agv_bringup's evaluation reads (scripts/evaluate): per robot the EKF,
       virtual robot, control state, detections, platform angles, BT state and cmd_vel, the ground
       truth (/vrpn_client_node/*), the start signal and /tf_static. Images are not recorded. -->
  <arg name="bag" doc="output bag path"/>
  <arg name="topics_regex" default="/robot[0-9]+/(ekf/odom|virtual_robot/pose|control/state|aruco/landmarks|aruco/devices|platform/angle|platform/goal_angle|bt/active|cmd_vel|wheel_ticks)|/vrpn_client_node/.*|/experiment/start|/sim/contact_count|/sim/contacts|/tf_static"
       doc="regular expression of the recorded topics"/>
  <node pkg="rosbag" type="record" name="recorder" args="-O $(arg bag) -e '$(arg topics_regex)' --lz4"/>
</launch>
