"""agv_bringup core (ROS-free): the readiness of a real team (start tool) and the base adapter."""
