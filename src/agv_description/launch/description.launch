<launch>
  <!-- Robot description of robot N in namespace /robotN:
       robot_state_publisher (URDF urdf/agv.urdf, tf_prefix robotN) publishes
         robotN/base_link -> body, wheels, hexagon, platform_link, cube, camera frames; platform_link turns with
       platform/joint_states (sensor_msgs/JointState of platform_joint, stamped by the firmware or the simulator).
       The map -> robotN/odom -> robotN/base_link transforms come from the EKF, not from here. -->
  <arg name="robot_id" doc="robot number N: namespace robotN, TF prefix robotN/"/>
  <arg name="urdf" default="$(find agv_description)/urdf/agv.urdf" doc="plain URDF of the AGV"/>

  <group ns="robot$(arg robot_id)">
    <param name="robot_description" textfile="$(arg urdf)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher" respawn="true" respawn_delay="1">
      <param name="tf_prefix" value="robot$(arg robot_id)"/>
      <param name="publish_frequency" value="20.0"/>
      <remap from="joint_states" to="platform/joint_states"/>
    </node>
  </group>
</launch>
