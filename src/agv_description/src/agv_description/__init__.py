"""agv_description: the AGV's geometry (URDF, robot.yaml) and a ROS-free reader of the URDF."""
