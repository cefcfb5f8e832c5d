<!-- make bench: the HIL chain (harness in real time + our bridge) for one robot. -->
<launch>
  <group ns="robot1">
    <rosparam command="load" ns="robot" file="$(find agv_bringup)/config/robot.yaml"/>
    <include file="$(find rotating_platform_arduino)/launch/hil.launch"/>
  </group>
</launch>
