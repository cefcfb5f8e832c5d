<!-- make bench: the HIL chain (harness in real time + a bridge: ours, or rosserial_python) for one robot. -->
<launch>
  <arg name="bridge" default="ours"/>
  <group ns="robot1">
    <!-- what the firmware asks for from robot.yaml (agv_description) -->
    <param name="robot/servo/max_speed_rad_s" value="3.0"/>
    <include file="$(find rotating_platform_arduino)/launch/hil.launch">
      <arg name="bridge" value="$(arg bridge)"/>
    </include>
  </group>
</launch>
