<!-- The rosserial host bridge for the platform firmware. Include inside <group ns="robotN">:
     topics platform/goal_angle and platform/joint_states then live under /robotN.
     bridge: auto = rosserial_python serial_node.py when installed, else ours; ours; rosserial_python. -->
<launch>
  <arg name="port" default="/dev/ttyACM0"/>
  <arg name="baud" default="115200"/>
  <arg name="bridge" default="auto"/>
  <arg name="sync_timeout_s" default="15.0"/>
  <node pkg="rotating_platform_arduino" type="serial_node" name="serial_node" output="screen"
        args="--bridge $(arg bridge)" required="false" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find rotating_platform_arduino)/config/platform.yaml"/>
    <param name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="sync_timeout_s" value="$(arg sync_timeout_s)"/>
  </node>
</launch>
