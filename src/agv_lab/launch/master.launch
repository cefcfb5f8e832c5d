<launch>
  <!-- What runs on the lab PC (roslaunch starts the roscore): the scenario in /scenario, rviz with
       agv_lab/rviz/agv_lab.rviz (installed with the package; images off, fits WiFi) and the markers node (/viz/markers), the start signal (/experiment/start) and the
       recorder (rosbag of every topic the evaluation reads). Publishes no TF.
       Real robots (docs/DEPLOYMENT.md): robot.launch sim:=false on each robot with ROS_MASTER_URI pointing here;
       ground truth from OptiTrack with mocap:=vrpn (drivers/mocap_vrpn.launch, /vrpn_client_node/robotN/pose).
       The run does not start by itself: `rosrun agv_bringup start` publishes /experiment/start once every robot
       is localized, `rosrun agv_bringup stop` stops every controller. start:=true (the simulator's
       sim_experiment.launch) publishes the start at the scenario's start_time_s after launch instead. -->
  <arg name="scenario" default="paper_experiment" doc="scenario name: agv_description/config/SCENARIO.yaml"/>
  <arg name="scenario_file" default="$(find agv_description)/config/$(arg scenario).yaml" doc="scenario YAML path"/>
  <arg name="rviz" default="true" doc="start rviz"/>
  <arg name="rviz_config" default="$(find agv_lab)/rviz/agv_lab.rviz" doc="rviz configuration (agv_lab.rviz: WiFi-friendly, images off; sim_experiment passes agv.rviz)"/>
  <arg name="markers" default="$(arg rviz)" doc="publish /viz/markers (needed by rviz's marker display)"/>
  <arg name="record" default="true" doc="record the evaluation's topics"/>
  <arg name="bag" default="$(env HOME)/agv_$(arg scenario).bag" doc="bag file (rosbag record -O)"/>
  <arg name="topics_regex" default="" doc="recorded topics (regex; empty: record.launch's default, every robotN)"/>
  <arg name="start" default="false" doc="true: publish /experiment/start start_time_s after launch; false: the operator runs `rosrun agv_bringup start`"/>
  <arg name="mocap" default="none" doc="ground truth: vrpn (OptiTrack through vrpn_client_ros, drivers/mocap_vrpn.launch) | none"/>
  <arg name="mocap_server" default="192.168.1.100" doc="mocap:=vrpn: the Motive PC's address"/>
  <arg name="duration" default="0" doc="end the run after this many s (0: the scenario's duration_s)"/>
  <arg name="timed" default="false" doc="true: end the whole launch after duration (the start node is required)"/>
  <arg name="diagnostics" default="false" doc="true: run diagnostic_aggregator with config/diagnostics_aggregator.yaml (/diagnostics_agg for rqt_robot_monitor); a clear error if that package is not installed"/>

  <rosparam command="load" file="$(arg scenario_file)" ns="/scenario"/>
  <param name="/rosout_disable_topics_generation" value="false"/>   <!-- why: robot.launch -->
  <node if="$(arg start)" pkg="agv_lab" type="experiment_node" name="experiment" output="screen" required="$(arg timed)">
    <rosparam command="load" file="$(find agv_lab)/config/experiment.yaml"/>
    <param name="duration_s" value="$(arg duration)" type="double"/>
    <param name="shutdown_at_end" value="$(arg timed)"/>
  </node>
  <include if="$(eval mocap == 'vrpn')" file="$(find agv_lab)/launch/drivers/mocap_vrpn.launch">
    <arg name="server" value="$(arg mocap_server)"/>
  </include>
  <node if="$(arg markers)" pkg="agv_lab" type="markers_node" name="markers" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find agv_lab)/config/markers.yaml"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)" respawn="false"/>
  <node if="$(arg diagnostics)" pkg="agv_lab" type="diagnostics_aggregator" name="diagnostic_aggregator" output="screen" respawn="false">
    <rosparam command="load" file="$(find agv_lab)/config/diagnostics_aggregator.yaml"/>
  </node>
  <include if="$(arg record)" file="$(find agv_lab)/launch/record.launch">
    <arg name="bag" value="$(arg bag)"/><arg name="topics_regex" value="$(arg topics_regex)"/>
  </include>
</launch>
