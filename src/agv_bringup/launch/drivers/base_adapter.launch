<launch>
  <!-- base:=joint_state|odometry: agv_bringup/base_adapter turns the lab's base driver output (base/joint_states
       or base/odom inside /robotN) into wheel_ticks, the EKF's input (INTERFACES.md "Base driver contract").
       Run the base driver itself from drivers_launch, remapped to those names, with cmd_vel in /robotN. -->
  <arg name="input" doc="joint_state (wheel joint positions) or odometry (body twist + robot.yaml wheel geometry)"/>
  <node pkg="agv_bringup" type="base_adapter" name="base_adapter" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find agv_bringup)/config/base_adapter.yaml"/>
    <param name="input" value="$(arg input)"/>
  </node>
</launch>
