# The observer's pose in map derived from one diamond landmark (SPEC Sec. 6).
int32 landmark_id
geometry_msgs/Pose2D robot_pose     # observer's base_link in map (Eqs. 19-23, 45)
float64[9] covariance
float32 distance             # camera to landmark, m
float32 reprojection_error_px
