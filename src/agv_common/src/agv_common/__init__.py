"""ROS-free facts and helpers shared by every agv_ws package.

One place for what several packages need: angle wrapping, rigid transforms, the scenario and
robot YAML schema, and the geometry of the rotating ArUco device and the diamond landmarks.
Nothing here imports rospy or message types.
"""
