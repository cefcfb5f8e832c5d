# Another robot's rotating device seen in one image (SPEC Secs. 4-5).
int32 robot_id               # owner of the markers (ID allocation of SPEC Sec. 2)
string method                # "paper" or "rigid"
geometry_msgs/Point center_camera   # averaged centre (Eq. 16), camera frame
float32 bearing              # atan2(x, z) of center_camera, rad (the PID's input)
geometry_msgs/Pose2D relative       # observed device in the observer's base_link
bool heading_valid           # false when no hexagon face was seen
geometry_msgs/Pose2D global  # observed device in map, via the observer's EKF pose
float64[9] covariance        # of relative (x, y, theta), row-major
MarkerObservation[] markers
