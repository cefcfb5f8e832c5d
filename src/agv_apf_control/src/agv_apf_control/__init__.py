"""Virtual-leader trajectory tracking with artificial potential field collision avoidance (SPEC
Secs. 9-10).
"""
