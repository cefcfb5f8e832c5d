# One ArUco marker of a device seen in one image (SPEC Secs. 3-4).
int32 id
float32 area_px              # Shoelace area (Eq. 13)
geometry_msgs/Point center   # device centre implied by this marker, camera frame (Eq. 11)
float32 pitch                # face rotation about the camera's vertical axis (Eq. 7)
float32 reprojection_error_px
bool ambiguous               # the two IPPE solutions were too close to tell apart
