<launch>
  <!-- rosbag record of what agv_lab's evaluation reads (scripts/evaluate): per robot the EKF,
       virtual robot, control state, detections, platform angles, BT state and cmd_vel, the ground
       truth (/vrpn_client_node/*), the start signal and /tf_static. Images are not recorded.
       run_experiment passes the team's own regex (agv_lab.launch_gen.record_topics_regex, the
       scenario's robot ids); the default records every robotN. -->
  <arg name="bag" doc="output bag path"/>
  <arg name="any_robot_regex" value="/robot[0-9]+/(ekf/odom|virtual_robot/pose|control/state|aruco/landmarks|aruco/devices|platform/joint_states|platform/goal_angle|bt/active|bt/tracked_robot|cmd_vel|wheel_ticks)|/vrpn_client_node/.*|/experiment/start|/sim/contact_count|/sim/contacts|/tf_static"/>
  <arg name="topics_regex" default="" doc="regular expression of the recorded topics (empty: any_robot_regex)"/>
  <arg name="regex" value="$(eval topics_regex or any_robot_regex)"/>
  <node pkg="rosbag" type="record" name="recorder" args="-O $(arg bag) -e '$(arg regex)' --lz4"/>
</launch>
