# Private parameters of agv_lab/markers_node (rviz markers of the experiment, topic /viz/markers).
rate_hz: 5.0                 # MarkerArray publishing rate, Hz
frame_id: map                # frame of every marker
path_min_step_m: 0.01        # a path keeps a new point only this far from the last one, m
path_max_points: 3000        # longest path kept per robot and kind (oldest points dropped)
circle_segments: 72          # polygon segments of an activation circle
detection_lifetime_s: 0.5    # a detected device's marker disappears this long after the detection, s
apf_r_param: control/r_m     # where r (Eq. 50) is found, relative to a moving robot's namespace (control_node's ~r_m)
apf_R_param: control/R_m     # where R (Eq. 50) is found, same
z_m: 0.01                    # height of circles and paths above the floor, m
log_throttle_s: 5.0          # period of repeated warnings, s
