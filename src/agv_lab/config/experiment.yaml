# Private parameters of agv_lab/experiment_node: publishes /experiment/start (std_msgs/Time,
# latched) at the scenario's start_time_s and, in a timed run, ends the launch after the duration.
duration_s: 0.0              # run length in (simulated) s; 0 = the scenario's duration_s; the launch arg `duration` overrides
shutdown_at_end: true        # true: leave after duration_s (the node is required, so roslaunch ends the run)
progress_period_s: 5.0       # a progress line on stdout every this many wall-clock s
clock_timeout_s: 60.0        # with use_sim_time, give up when no /clock arrives within this wall-clock time, s
