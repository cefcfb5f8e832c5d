"""EKF fusing wheel encoders and landmark poses, with the TF map -> odom -> base_link (SPEC Sec.
7).
"""
