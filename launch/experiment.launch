<launch>
  <!-- Workspace entry point: the simulated experiment of a scenario with a committed team launch
       (agv_lab/launch/sim_experiment.launch; the paper's by default). roslaunch launch/experiment.launch rviz:=true
       Any other scenario: src/agv_lab/scripts/run_experiment (or generate_launch) writes its launch. -->
  <arg name="scenario" default="paper_experiment" doc="agv_description/config/SCENARIO.yaml"/>
  <arg name="rviz" default="false" doc="watch in rviz"/>
  <arg name="record" default="false" doc="record the evaluation's topics"/>
  <arg name="duration" default="0" doc="simulated s (0: the scenario's)"/>
  <arg name="timed" default="true" doc="end after the duration"/>
  <include file="$(find agv_lab)/launch/sim_experiment.launch">
    <arg name="scenario" value="$(arg scenario)"/><arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/><arg name="duration" value="$(arg duration)"/>
    <arg name="timed" value="$(arg timed)"/>
  </include>
</launch>
