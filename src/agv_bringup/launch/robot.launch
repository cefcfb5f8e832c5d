<launch>
  <!-- Everything of one robot N, in namespace /robotN (one file for every robot; include it once per robot).
       Nodes: robot_state_publisher (description.launch), aruco, ekf, bt,
       control (moving robots only), and the hardware: agv_sim hardware (sim:=true; with hil:=true its
       servo is the firmware in simavr, rotating_platform_arduino/hil.launch) or, on a real robot
       (sim:=false), the platform's rosserial bridge serial_node on serial_port (platform.launch); bridge:=auto
       (default) runs rosserial_python's serial_node.py when that package is installed, else ours.
       TF: robotN/base_link -> device frames (robot_state_publisher); map -> robotN/odom -> robotN/base_link (ekf).
       A real robot (sim:=false): the camera driver from launch/drivers/ (camera:=realsense|usb_cam|none), the base
       driver from the lab's drivers_launch:=FILE (it receives robot_id; it publishes wheel_ticks and takes cmd_vel
       in this namespace, INTERFACES.md "Base driver contract"), or its JointState / Odometry through
       base:=joint_state|odometry (drivers/base_adapter.launch); driver_watchdog logs an error naming every driver
       topic that stays silent (config/watchdog.yaml). sim has no default: a forgotten argument must not drive a
       real robot on simulated hardware. A real robot never writes /scenario (master.launch loads it). -->
  <arg name="robot_id" doc="robot number N (namespace robotN, TF prefix robotN/, marker ids of SPEC Sec. 2)"/>
  <arg name="scenario" default="paper_experiment" doc="scenario name: agv_description/config/SCENARIO.yaml"/>
  <arg name="scenario_file" default="$(find agv_description)/config/$(arg scenario).yaml" doc="scenario YAML path"/>
  <arg name="load_scenario" default="false" doc="with sim:=true only: load the scenario into /scenario (a robot simulated alone; master.launch loads it otherwise)"/>
  <arg name="robot_config" default="$(find agv_description)/config/robot.yaml" doc="hardware YAML loaded into robotN/robot (the robot's own files: nominal or calibrated)"/>
  <arg name="sim_robot_config" default="$(arg robot_config)" doc="sim: the robot.yaml the simulator draws this robot's truth from (nominal numbers + the scenario's imperfections; run_experiment --calibration keeps it nominal while robot_config is calibrated)"/>
  <arg name="sim" doc="required: true = agv_sim hardware node; false = the real robot's drivers"/>
  <arg name="hil" default="false" doc="with sim:=true: the platform firmware in simavr (HIL) instead of the simulated servo"/>
  <arg name="moving" default="true" doc="true: run the tracking controller (control); false: a static obstacle robot"/>
  <arg name="serial_port" default="/dev/ttyACM0" doc="rosserial port of the platform's Arduino (real robot)"/>
  <arg name="bridge" default="auto" doc="platform serial bridge (real robot and HIL): auto = rosserial_python serial_node.py when installed, else rotating_platform_arduino's; ours; rosserial_python"/>
  <arg name="respawn" default="true" doc="restart aruco, bt and the description nodes when they die"/>
  <arg name="seed" default="" doc="sim: the simulator's noise seed (sensor and placement noise; empty: sim.yaml's hardware.seed)"/>
  <arg name="required" default="false" doc="true: hardware (sim), ekf and control are required (their death ends the launch; run_experiment)"/>
  <arg name="drivers_launch" default="" doc="real robot: the lab's launch file of the base driver (and any other driver), included in robotN (args robot_id)"/>
  <arg name="camera" default="realsense" doc="real robot: camera driver, realsense | usb_cam | none (none: drivers_launch publishes camera/color/*)"/>
  <arg name="base" default="none" doc="real robot: none (drivers_launch publishes wheel_ticks) | joint_state | odometry (base_adapter)"/>
  <arg name="perception" default="" doc="control's perception: paper | network | both (empty: control.yaml's, paper)"/>
  <arg name="description" default="true" doc="robot_state_publisher (the TF of the robot's parts); false in headless simulator runs, where nothing reads that TF"/>

  <rosparam if="$(eval sim and load_scenario)" command="load" file="$(arg scenario_file)" ns="/scenario"/>
  <!-- Set, so rospy never asks the master for it: unset, every rospy log call of a robot whose WiFi is
       down blocks on that request until the link is back (ros/ros_comm#2337; docs/DEPLOYMENT.md).
       false keeps rosout's topic lists, the ROS default. -->
  <param name="/rosout_disable_topics_generation" value="false"/>
  <include if="$(arg description)" file="$(find agv_description)/launch/description.launch"><arg name="robot_id" value="$(arg robot_id)"/></include>

  <group ns="robot$(arg robot_id)">
    <param name="robot_id" value="$(arg robot_id)" type="int"/>
    <rosparam command="load" file="$(arg robot_config)" ns="robot"/>

    <!-- hardware: the simulator (with the HIL platform when hil:=true) or the real platform driver -->
    <node if="$(arg sim)" pkg="agv_sim" type="hardware_node" name="hardware" required="$(arg required)">
      <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
      <rosparam command="load" file="$(arg sim_robot_config)" ns="sim_robot"/>  <!-- ~sim_robot: the truth's basis -->
      <param if="$(arg hil)" name="hardware/servo" value="external"/>  <!-- sim.yaml hardware.servo -->
      <param if="$(eval seed != '')" name="hardware/seed" value="$(arg seed)" type="int"/>  <!-- sim.yaml hardware.seed -->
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
    <include if="$(eval not sim and camera != 'none')" file="$(find agv_bringup)/launch/drivers/camera_$(arg camera).launch">
      <arg name="robot_id" value="$(arg robot_id)"/>
    </include>
    <include if="$(eval not sim and base != 'none')" file="$(find agv_bringup)/launch/drivers/base_adapter.launch">
      <arg name="input" value="$(arg base)"/>
    </include>
    <node unless="$(arg sim)" pkg="agv_bringup" type="driver_watchdog" name="driver_watchdog" respawn="true" respawn_delay="1">
      <rosparam command="load" file="$(find agv_bringup)/config/watchdog.yaml"/>
    </node>

    <!-- perception, estimation, behaviour, control -->
    <node pkg="agv_aruco" type="aruco_node" name="aruco" respawn="$(arg respawn)" respawn_delay="1">
      <rosparam command="load" file="$(find agv_aruco)/config/aruco.yaml"/>
      <rosparam if="$(eval sim and not hil)" param="joint_states_publishers">[hardware]</rosparam>
      <rosparam if="$(eval hil or not sim)" param="joint_states_publishers">[serial_node]</rosparam>
    </node>
    <node pkg="agv_ekf" type="ekf_node" name="ekf" required="$(arg required)">
      <rosparam command="load" file="$(find agv_ekf)/config/ekf.yaml"/>
      <!-- who may publish the sensor data the EKF trusts (ekf.yaml: [] = any): the simulator's hardware node,
           the platform bridge (real robot and HIL), this robot's vision; a real robot's base driver is the lab's, left open -->
      <rosparam if="$(arg sim)" param="wheel_ticks_publishers">[hardware]</rosparam>
      <rosparam if="$(eval sim and not hil)" param="joint_states_publishers">[hardware]</rosparam>
      <rosparam if="$(eval hil or not sim)" param="joint_states_publishers">[serial_node]</rosparam>
      <rosparam param="landmarks_publishers">[aruco]</rosparam>
    </node>
    <node pkg="agv_bt" type="bt_node" name="bt" respawn="$(arg respawn)" respawn_delay="1">
      <rosparam command="load" file="$(find agv_bt)/config/bt.yaml"/>
      <rosparam param="devices_publishers">[aruco]</rosparam>   <!-- detections only from this robot's vision -->
    </node>
    <node if="$(arg moving)" pkg="agv_apf_control" type="control_node" name="control" required="$(arg required)">
      <rosparam command="load" file="$(find agv_apf_control)/config/control.yaml"/>
      <param if="$(eval perception != '')" name="perception" value="$(arg perception)"/>
      <rosparam param="devices_publishers">[aruco]</rosparam>   <!-- a forged detection moved a static robot's track -->
    </node>
  </group>
</launch>
