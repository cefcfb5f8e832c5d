"""Calibration tools of a lab (docs/CALIBRATION.md): ROS-free cores; the scripts in
agv_lab/scripts read bags and write the calibrated robot.yaml / scenario blocks."""
