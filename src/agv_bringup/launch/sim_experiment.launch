<launch>
  <!-- The paper's experiment in the simulator, on one machine with simulated time (/use_sim_time):
       the world node /sim_world (renders the cameras, publishes /clock and the ground truth
       /vrpn_client_node/robotN/pose), four robots from robot.launch, the start signal and, optionally,
       rviz and the recorder. Headless by default. TF: per robot as in robot.launch.
       The four includes mirror the scenario's robots (ids, moving); test/unit/test_launch_files.py
       checks them against config/paper_experiment.yaml. -->
  <arg name="scenario" default="paper_experiment" doc="scenario name: agv_bringup/config/SCENARIO.yaml"/>
  <arg name="scenario_file" default="$(find agv_bringup)/config/$(arg scenario).yaml" doc="scenario YAML path"/>
  <arg name="rviz" default="false" doc="start rviz (and the markers node) to watch"/>
  <arg name="markers" default="$(arg rviz)" doc="publish /viz/markers (for an rviz started elsewhere)"/>
  <arg name="record" default="false" doc="record the evaluation's topics to bag"/>
  <arg name="bag" default="$(env HOME)/agv_$(arg scenario).bag" doc="bag file"/>
  <arg name="duration" default="0" doc="simulated run length, s (0: the scenario's duration_s)"/>
  <arg name="timed" default="true" doc="end the launch when the duration is over"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="agv_sim" type="world_node" name="sim_world" required="true">
    <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
  </node>

  <include file="$(find agv_bringup)/launch/master.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="markers" value="$(arg markers)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="timed" value="$(arg timed)"/>
    <arg name="start" value="true"/>   <!-- the simulated run starts by itself; real runs: rosrun agv_bringup start -->
  </include>

  <include file="$(find agv_bringup)/launch/robot.launch">
    <arg name="robot_id" value="1"/><arg name="moving" value="true"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/><arg name="load_scenario" value="false"/><arg name="sim" value="true"/>
  </include>
  <include file="$(find agv_bringup)/launch/robot.launch">
    <arg name="robot_id" value="2"/><arg name="moving" value="true"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/><arg name="load_scenario" value="false"/><arg name="sim" value="true"/>
  </include>
  <include file="$(find agv_bringup)/launch/robot.launch">
    <arg name="robot_id" value="3"/><arg name="moving" value="false"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/><arg name="load_scenario" value="false"/><arg name="sim" value="true"/>
  </include>
  <include file="$(find agv_bringup)/launch/robot.launch">
    <arg name="robot_id" value="4"/><arg name="moving" value="false"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/><arg name="load_scenario" value="false"/><arg name="sim" value="true"/>
  </include>
</launch>
