"""Dynamixel AX-12A platform servo (SPEC Sec. 2), no ROS.

Raw positions 0..steps-1 over ``range_deg`` (1024 over 300 deg, 0.29 deg/step); raw
``center_raw`` (512) is theta_p = 0 (looking forward). A goal is clamped to
[min_angle_deg, max_angle_deg] (never wrapped) and quantized to a raw step, as the firmware sends
it; the horn moves towards it at ``max_speed_rad_s``; the feedback is the raw position of the horn
(plus optional +-``feedback_noise_steps`` jitter) converted back to rad.
"""
import math

import numpy as np


def angle_to_raw(theta_rad, servo):
    """Nearest raw step of an angle, clamped to the servo's range and the register 0..steps-1."""
    lo, hi = math.radians(servo.min_angle_deg), math.radians(servo.max_angle_deg)
    raw = int(round(servo.center_raw + min(max(theta_rad, lo), hi) / servo.rad_per_step))
    return min(max(raw, 0), servo.steps - 1)


def raw_to_angle(raw, servo):
    """theta_p of a raw position, rad."""
    return (int(raw) - servo.center_raw) * servo.rad_per_step


class AX12Servo:
    """``servo``: config.Servo (robot.yaml); ``params``: ServoParams."""

    def __init__(self, servo, params, theta_rad=0.0, rng=None):
        self.servo, self.params = servo, params
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.theta_rad = float(theta_rad)             # true horn angle
        self.goal_rad = raw_to_angle(angle_to_raw(theta_rad, servo), servo)
        self.rate_rad_s = 0.0

    def set_goal(self, goal_rad):
        """Goal Position register: clamped and quantized (the firmware's conversion)."""
        self.goal_rad = raw_to_angle(angle_to_raw(float(goal_rad), self.servo), self.servo)

    def step(self, dt_s):
        """Speed-limited motion towards the goal over dt_s."""
        error = self.goal_rad - self.theta_rad
        move = max(-self.servo.max_speed_rad_s * dt_s, min(self.servo.max_speed_rad_s * dt_s, error))
        self.theta_rad += move
        self.rate_rad_s = move / dt_s if dt_s > 0.0 else 0.0

    def feedback_raw(self):
        """Present Position register (quantized, optional jitter)."""
        raw = angle_to_raw(self.theta_rad, self.servo)
        jitter = self.params.feedback_noise_steps
        if jitter:
            raw = min(max(raw + int(self.rng.integers(-jitter, jitter + 1)), 0), self.servo.steps - 1)
        return raw

    def feedback_rad(self):
        """theta_p as the firmware publishes it on platform/joint_states, rad."""
        return raw_to_angle(self.feedback_raw(), self.servo)
