# The tracking controller's internals for evaluation (SPEC Secs. 9-10).
Header header
geometry_msgs/Pose2D virtual_pose
geometry_msgs/Pose2D estimate
float64 e_x                  # errors in the robot frame (Eq. 59)
float64 e_y
float64 e_theta
float64 apf_x                # summed APF gradient, global frame (Eq. 56)
float64 apf_y
float64 v                    # commanded
float64 omega
int32[] active_obstacles     # robot ids (or -k for static obstacle k) inside R
