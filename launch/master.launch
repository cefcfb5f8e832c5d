<launch>
  <!-- Workspace entry point: the lab PC (agv_lab/launch/master.launch): scenario, rviz, markers,
       start signal, recorder. roslaunch launch/master.launch bag:=/data/run1.bag -->
  <arg name="scenario" default="paper_experiment" doc="agv_description/config/SCENARIO.yaml"/>
  <arg name="rviz" default="true" doc="start rviz"/>
  <arg name="record" default="true" doc="record the evaluation's topics"/>
  <arg name="bag" default="$(env HOME)/agv_$(arg scenario).bag" doc="bag file"/>
  <include file="$(find agv_lab)/launch/master.launch">
    <arg name="scenario" value="$(arg scenario)"/><arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/><arg name="bag" value="$(arg bag)"/>
  </include>
</launch>
