"""ArUco vision: relative poses of other robots' rotating devices and the robot's global pose from
ChArUco diamond landmarks (SPEC Secs. 3-6).
"""
