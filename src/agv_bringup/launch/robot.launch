<launch>
  <!-- Everything of one robot N, in namespace /robotN (one file for every robot; include it once per robot).
       Nodes: robot_state_publisher + platform_joint_relay (description.launch), aruco, ekf, bt,
       control (moving robots only), and the hardware: agv_sim hardware (sim:=true; with hil:=true its
       servo is the firmware in simavr, rotating_platform_arduino/hil.launch) or, on a real robot
       (sim:=false), the platform's rosserial bridge serial_node on serial_port (platform.launch); bridge:=auto
       (default) runs rosserial_python's serial_node.py when that package is installed, else ours.
       TF: robotN/base_link -> device frames (robot_state_publisher); map -> robotN/odom -> robotN/base_link (ekf).
       A real robot's camera driver and low-level controller publish camera/color/*, wheel_ticks and
       take cmd_vel in this namespace (INTERFACES.md); they are the lab's own launch file, included
       here when drivers_launch:=FILE is given (it receives robot_id). -->
  <arg name="robot_id" doc="robot number N (namespace robotN, TF prefix robotN/, marker ids of SPEC Sec. 2)"/>
  <arg name="scenario" default="paper_experiment" doc="scenario name: agv_bringup/config/SCENARIO.yaml"/>
  <arg name="scenario_file" default="$(find agv_bringup)/config/$(arg scenario).yaml" doc="scenario YAML path"/>
  <arg name="load_scenario" default="true" doc="load the scenario into /scenario (false when the caller already did)"/>
  <arg name="robot_config" default="$(find agv_bringup)/config/robot.yaml" doc="hardware YAML loaded into robotN/robot"/>
  <arg name="sim" default="true" doc="true: agv_sim hardware node; false: real drivers"/>
  <arg name="hil" default="false" doc="with sim:=true: the platform firmware in simavr (HIL) instead of the simulated servo"/>
  <arg name="moving" default="true" doc="true: run the tracking controller (control); false: a static obstacle robot"/>
  <arg name="serial_port" default="/dev/ttyACM0" doc="rosserial port of the platform's Arduino (real robot)"/>
  <arg name="bridge" default="auto" doc="platform serial bridge (real robot and HIL): auto = rosserial_python serial_node.py when installed, else rotating_platform_arduino's; ours; rosserial_python"/>
  <arg name="respawn" default="true" doc="restart aruco, bt and the description nodes when they die"/>
  <arg name="drivers_launch" default="" doc="real robot: the lab's launch file of camera driver and low-level controller, included in robotN (args robot_id)"/>

  <rosparam if="$(arg load_scenario)" command="load" file="$(arg scenario_file)" ns="/scenario"/>
  <!-- Set, so rospy never asks the master for it: unset, every rospy log call of a robot whose WiFi is
       down blocks on that request until the link is back (ros/ros_comm#2337; docs/DEPLOYMENT.md).
       false keeps rosout's topic lists, the ROS default. -->
  <param name="/rosout_disable_topics_generation" value="false"/>
  <include file="$(find agv_bringup)/launch/description.launch"><arg name="robot_id" value="$(arg robot_id)"/></include>

  <group ns="robot$(arg robot_id)">
    <param name="robot_id" value="$(arg robot_id)" type="int"/>
    <rosparam command="load" file="$(arg robot_config)" ns="robot"/>

    <!-- hardware: the simulator (with the HIL platform when hil:=true) or the real platform driver -->
    <node if="$(arg sim)" pkg="agv_sim" type="hardware_node" name="hardware">
      <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
      <param if="$(arg hil)" name="hardware/servo" value="external"/>  <!-- sim.yaml hardware.servo -->
    </node>
    <include if="$(arg hil)" file="$(find rotating_platform_arduino)/launch/hil.launch">
      <arg name="bridge" value="$(arg bridge)"/>
    </include>
    <include unless="$(arg sim)" file="$(find rotating_platform_arduino)/launch/platform.launch">
      <arg name="port" value="$(arg serial_port)"/>
      <arg name="bridge" value="$(arg bridge)"/>
    </include>
    <include if="$(eval not sim and drivers_launch != '')" file="$(arg drivers_launch)" pass_all_args="false">
      <arg name="robot_id" value="$(arg robot_id)"/>
    </include>

    <!-- perception, estimation, behaviour, control -->
    <node pkg="agv_aruco" type="aruco_node" name="aruco" respawn="$(arg respawn)" respawn_delay="1">
      <rosparam command="load" file="$(find agv_aruco)/config/aruco.yaml"/>
    </node>
    <node pkg="agv_ekf" type="ekf_node" name="ekf">
      <rosparam command="load" file="$(find agv_ekf)/config/ekf.yaml"/>
    </node>
    <node pkg="agv_bt" type="bt_node" name="bt" respawn="$(arg respawn)" respawn_delay="1">
      <rosparam command="load" file="$(find agv_bt)/config/bt.yaml"/>
    </node>
    <node if="$(arg moving)" pkg="agv_apf_control" type="control_node" name="control">
      <rosparam command="load" file="$(find agv_apf_control)/config/control.yaml"/>
    </node>
  </group>
</launch>
