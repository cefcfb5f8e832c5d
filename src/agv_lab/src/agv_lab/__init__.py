"""agv_lab core (ROS-free): the lab PC's experiment runner and suite, evaluation of recorded runs, figures
and the report, rviz marker geometry, team launch generation and the calibration tools."""
