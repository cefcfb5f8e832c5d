<launch>
  <!-- A scenario's experiment in the simulator, on one machine with simulated time (/use_sim_time):
       the world node /sim_world (renders the cameras, publishes /clock and the ground truth
       /vrpn_client_node/robotN/pose), the scenario's robots from the team launch `team` (one
       robot.launch each, GENERATED from the scenario by agv_lab.launch_gen: roslaunch XML cannot
       loop), master.launch (the start signal and, optionally, rviz and the recorder). Headless by default.
       Team files: launch/teams/NAME.launch for the committed scenarios the rostests use (a unit test keeps
       them equal to the generator's output); run_experiment writes team.launch and experiment.launch of any
       scenario into its results folder (scripts/generate_launch SCENARIO -o DIR does the same by hand).
       TF: per robot as in robot.launch (the parts' TF only with description:=true, the default when rviz
       or markers are on: headless runs skip robot_state_publisher and the joint relay). -->
  <arg name="scenario" default="paper_experiment" doc="scenario name: agv_description/config/SCENARIO.yaml"/>
  <arg name="scenario_file" default="$(find agv_description)/config/$(arg scenario).yaml" doc="scenario YAML path"/>
  <arg name="sim_scenario_file" default="$(arg scenario_file)" doc="the scenario the simulator builds its world from (/sim/scenario: landmark poses before the imperfections, the imperfections block); run_experiment --calibration passes the lab's file here and the calibrated one as scenario_file"/>
  <arg name="team" default="$(find agv_lab)/launch/teams/$(arg scenario).launch" doc="the scenario's generated team launch"/>
  <arg name="required" default="false" doc="true: every robot's hardware, ekf and control node is required (run_experiment)"/>
  <arg name="seed" default="" doc="the simulator's noise seed (sensor and placement noise; empty: agv_sim/config/sim.yaml's)"/>
  <arg name="rviz" default="false" doc="start rviz (and the markers node) to watch"/>
  <arg name="rviz_config" default="$(find agv_lab)/rviz/agv.rviz" doc="rviz configuration (run_experiment: one with the team's robot models)"/>
  <arg name="markers" default="$(arg rviz)" doc="publish /viz/markers (for an rviz started elsewhere)"/>
  <arg name="description" default="$(arg markers)" doc="robot_state_publisher + joint relay per robot (the parts' TF: for rviz; headless runs skip them)"/>
  <arg name="record" default="false" doc="record the evaluation's topics to bag"/>
  <arg name="topics_regex" default="" doc="recorded topics (empty: record.launch's default, every robotN)"/>
  <arg name="bag" default="$(env HOME)/agv_$(arg scenario).bag" doc="bag file"/>
  <arg name="duration" default="0" doc="simulated run length, s (0: the scenario's duration_s)"/>
  <arg name="timed" default="true" doc="end the launch when the duration is over"/>

  <param name="/use_sim_time" value="true"/>
  <rosparam command="load" file="$(arg sim_scenario_file)" ns="/sim/scenario"/>
  <node pkg="agv_sim" type="world_node" name="sim_world" required="true">
    <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
  </node>

  <include file="$(find agv_lab)/launch/master.launch">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
    <arg name="markers" value="$(arg markers)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="topics_regex" value="$(arg topics_regex)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="timed" value="$(arg timed)"/>
    <arg name="start" value="true"/>   <!-- the simulated run starts by itself; real runs: rosrun agv_bringup start -->
  </include>

  <include file="$(arg team)">
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="description" value="$(arg description)"/>
  </include>
</launch>
