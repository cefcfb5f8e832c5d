<launch>
  <!-- Workspace entry point: one real robot (agv_bringup/launch/robot.launch sim:=false), run on the robot
       with ROS_MASTER_URI at the lab PC. roslaunch launch/robot.launch robot_id:=1 moving:=true -->
  <arg name="robot_id" doc="robot number N"/>
  <arg name="moving" default="true" doc="run the tracking controller"/>
  <arg name="scenario" default="paper_experiment" doc="agv_description/config/SCENARIO.yaml"/>
  <arg name="serial_port" default="/dev/ttyACM0" doc="the platform's Arduino"/>
  <arg name="bridge" default="auto" doc="platform bridge: auto (rosserial_python if installed), ours, rosserial_python"/>
  <arg name="camera" default="realsense" doc="camera driver: realsense | usb_cam | none"/>
  <arg name="base" default="none" doc="base: none (drivers_launch publishes wheel_ticks) | joint_state | odometry"/>
  <arg name="drivers_launch" default="" doc="the lab's base driver launch file (gets robot_id)"/>
  <include file="$(find agv_bringup)/launch/robot.launch">
    <arg name="robot_id" value="$(arg robot_id)"/><arg name="moving" value="$(arg moving)"/>
    <arg name="scenario" value="$(arg scenario)"/><arg name="serial_port" value="$(arg serial_port)"/>
    <arg name="sim" value="false"/><arg name="drivers_launch" value="$(arg drivers_launch)"/>
    <arg name="bridge" value="$(arg bridge)"/>
    <arg name="camera" value="$(arg camera)"/><arg name="base" value="$(arg base)"/>
  </include>
</launch>
