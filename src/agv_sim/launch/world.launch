<!-- The simulated lab: one world node (/sim_world). Publishes /clock when /use_sim_time is true
     (set it before including this file), /vrpn_client_node/robotN/pose (ground truth, frame map,
     evaluation only), /sim/world_state, /sim/contacts, /sim/contact_count. Publishes no TF.
     Needs /scenario and /robotN/robot of every simulated robot on the parameter server. -->
<launch>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="robots" default="[]" doc="robot ids to simulate and wait for, e.g. [1, 2]; [] = every robot of /scenario"/>
  <node pkg="agv_sim" type="world_node" name="sim_world" output="screen" required="true">
    <rosparam command="load" file="$(find agv_sim)/config/sim.yaml"/>
    <param name="world/real_time_factor" value="$(arg real_time_factor)"/>
    <rosparam param="world/robots" subst_value="true">$(arg robots)</rosparam>
  </node>
</launch>
