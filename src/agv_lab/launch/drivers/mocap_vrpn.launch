<launch>
  <!-- mocap:=vrpn (master.launch, lab PC): OptiTrack / Motive ground truth through vrpn_client_ros, published as
       /vrpn_client_node/robotN/pose (geometry_msgs/PoseStamped, frame map), the topic the recorder and the
       evaluation read. Motive's rigid bodies must be named robot1, robot2, ... and its frame aligned with the
       scenario's map (docs/DEPLOYMENT.md). broadcast_tf false: ground truth never enters TF (nothing may use it). -->
  <arg name="driver_package" default="$(find vrpn_client_ros)"
       doc="mocap:=vrpn needs the vrpn_client_ros package: sudo apt install ros-noetic-vrpn-client-ros (or mocap:=none)"/>
  <arg name="server" default="192.168.1.100" doc="host name or address of the Motive PC (VRPN server)"/>
  <arg name="port" default="3883" doc="VRPN port"/>
  <arg name="trackers" default="[robot1, robot2, robot3, robot4]" doc="rigid-body names, one robotN per scenario robot"/>
  <node pkg="vrpn_client_ros" type="vrpn_client_node" name="vrpn_client_node" output="screen" respawn="true" respawn_delay="2">
    <param name="server" value="$(arg server)"/>
    <param name="port" value="$(arg port)"/>
    <param name="frame_id" value="map"/>
    <param name="broadcast_tf" value="false"/>
    <param name="use_server_time" value="false"/>
    <param name="update_frequency" value="100.0"/>
    <param name="refresh_tracker_frequency" value="0.0"/>
    <rosparam param="trackers" subst_value="true">$(arg trackers)</rosparam>
  </node>
</launch>
