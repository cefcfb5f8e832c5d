"""Perception behaviour tree (py_trees) deciding where the rotating camera looks, with the platform
PID (SPEC Secs. 8, 11).
"""
