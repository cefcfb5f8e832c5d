<!-- One robot's simulated hardware (node "hardware"). Include it INSIDE the robot's namespace,
     e.g. <group ns="robot1"><include file="$(find agv_sim)/launch/hardware.launch">
     <arg name="robot_id" value="1"/></include></group> (robot.launch already is in it).
     Integrates cmd_vel, publishes wheel_ticks, platform/joint_states (servo:=model),
     camera/color/image_raw and camera/color/camera_info (frame robotN/camera_color_optical_frame),
     takes platform/goal_angle; exchanges true states with the world node on /sim/robot_state and
     /sim/world_state. Publishes no TF. Sets robot_id and loads robot.yaml as robot unless told not to. -->
<launch>
  <arg name="robot_id" doc="N of the enclosing namespace robotN (1, 2, ...)"/>
  <arg name="servo" default="model" doc="model: simulated AX-12A; external: a real firmware (simavr HIL) publishes platform/joint_states"/>
  <arg name="load_robot_params" default="true" doc="set robot_id and load robot.yaml here (false when bringup already did)"/>
  <arg name="robot_yaml" default="$(find agv_description)/config/robot.yaml" doc="hardware file loaded as robot"/>
  <arg name="seed" default="1" doc="randomness of this robot = seed * 1000 + robot_id"/>
  <param if="$(arg load_robot_params)" name="robot_id" value="$(arg robot_id)"/>
  <rosparam if="$(arg load_robot_params)" command="load" file="$(arg robot_yaml)" ns="robot"/>
  <node pkg="agv_sim" type="hardware_node" name="hardware" output="screen">
    <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
    <param name="hardware/servo" value="$(arg servo)"/>
    <param name="hardware/seed" value="$(arg seed)"/>
  </node>
</launch>
