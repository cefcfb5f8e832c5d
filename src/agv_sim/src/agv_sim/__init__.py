"""Simulator of the AGVs' hardware and the lab: per-robot hardware nodes (drive, encoders, AX-12A
servo, camera rendering) and a world node (OptiTrack ground truth, /clock).
"""
