"""Differential-drive base with its low-level wheel controller, encoders and slip (no ROS).

The low-level controller turns ``cmd_vel`` (v, omega) into wheel rim-speed set points with the
NOMINAL geometry of robot.yaml (what the firmware believes), limits them, and tracks them with a
first-order lag and an acceleration limit. The ground sees the TRUE wheel radii and separation
(nominal times ``1 + error``) and loses a slip fraction that follows an Ornstein-Uhlenbeck
process, so wheel odometry with the nominal numbers drifts as on a real robot. Encoders count the
wheel's rotation (``ticks_per_revolution``), never the slip.
"""
import math

import numpy as np

from agv_common.angles import wrap_angle

LEFT, RIGHT = 0, 1


def wheel_setpoints(v_m_s, omega_rad_s, separation_m, max_wheel_speed_m_s):
    """Rim-speed set points (left, right), m/s: v -+ omega L / 2 (inverse of Eq. 42), each clipped."""
    half = omega_rad_s * separation_m / 2.0
    return np.clip([v_m_s - half, v_m_s + half], -max_wheel_speed_m_s, max_wheel_speed_m_s)


def unicycle_step(pose, v_m_s, omega_rad_s, dt_s):
    """Exact integration of Eq. 53 over dt for constant (v, omega): an arc (a line if omega = 0)."""
    x, y, theta = pose
    if abs(omega_rad_s) < 1e-9:
        return (x + v_m_s * dt_s * math.cos(theta), y + v_m_s * dt_s * math.sin(theta), theta)
    radius = v_m_s / omega_rad_s
    theta_new = theta + omega_rad_s * dt_s
    return (x + radius * (math.sin(theta_new) - math.sin(theta)),
            y - radius * (math.cos(theta_new) - math.cos(theta)), wrap_angle(theta_new))


def wrap_int32(count):
    """An integer counter wrapped like an int32 register."""
    return int((int(count) + 2 ** 31) % 2 ** 32 - 2 ** 31)


class DiffDrive:
    """One robot's base. ``drive`` is ``config.Drive`` (nominal), ``params`` ``DriveParams``."""

    def __init__(self, drive, params, pose, rng=None):
        self.drive, self.params = drive, params
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.dt_s = 1.0 / params.physics_rate_hz
        self.pose = tuple(float(v) for v in pose)
        self.rim_speed = np.zeros(2)          # controller's wheel speeds (nominal radius), m/s
        self.wheel_angle = np.zeros(2)        # rad, what the encoders measure
        self.slip = np.full(2, params.slip_mean)
        self.ground_distance = np.zeros(2)    # signed distance each wheel's contact point travelled, m
        self.true_radius = drive.wheel_radius_m * (1.0 + np.asarray(params.wheel_radius_error, dtype=float))
        self.true_separation = drive.wheel_separation_m * (1.0 + params.wheel_separation_error)
        self.cmd = (0.0, 0.0)
        self.cmd_age_s = math.inf
        self.v_m_s, self.omega_rad_s = 0.0, 0.0

    def set_cmd(self, v_m_s, omega_rad_s):
        """A new cmd_vel; it holds until the next one or until ``cmd_timeout_s``."""
        self.cmd = (float(v_m_s), float(omega_rad_s))
        self.cmd_age_s = 0.0

    def _slip_step(self):
        p = self.params
        if p.slip_std == 0.0:
            self.slip[:] = p.slip_mean
            return
        a = self.dt_s / p.slip_correlation_s
        noise = self.rng.standard_normal(2) * (p.slip_std * math.sqrt(2.0 * a))
        for i in (LEFT, RIGHT):
            self.slip[i] += a * (p.slip_mean - self.slip[i]) + noise[i]

    def _track(self, speed, target):
        """One step of the wheel loop: first-order lag, acceleration limit, no overshoot."""
        p = self.params
        limit = p.max_wheel_accel_m_s2
        rate = min(max((target - speed) / p.lag_time_constant_s, -limit), limit)
        new = speed + rate * self.dt_s
        return target if (target - speed) * (target - new) < 0.0 else new

    def step(self):
        """Advance one physics step of ``dt_s`` (scalar arithmetic: this runs 200 times a second)."""
        p, d, dt = self.params, self.drive, self.dt_s
        v_cmd, w_cmd = self.cmd if self.cmd_age_s <= p.cmd_timeout_s else (0.0, 0.0)
        self.cmd_age_s += dt
        half, vmax = w_cmd * d.wheel_separation_m / 2.0, d.max_wheel_speed_m_s
        targets = (min(max(v_cmd - half, -vmax), vmax), min(max(v_cmd + half, -vmax), vmax))
        self._slip_step()
        ground = [0.0, 0.0]
        for i in (LEFT, RIGHT):
            self.rim_speed[i] = self._track(float(self.rim_speed[i]), targets[i])
            wheel_rate = self.rim_speed[i] / d.wheel_radius_m          # rad/s, encoders see this
            self.wheel_angle[i] += wheel_rate * dt
            ground[i] = wheel_rate * float(self.true_radius[i]) * (1.0 - float(self.slip[i]))
            self.ground_distance[i] += ground[i] * dt
        self.v_m_s = 0.5 * (ground[LEFT] + ground[RIGHT])
        self.omega_rad_s = (ground[RIGHT] - ground[LEFT]) / self.true_separation
        self.pose = unicycle_step(self.pose, self.v_m_s, self.omega_rad_s, dt)

    def displace(self, dx_m, dy_m):
        """Move the body without turning the wheels (a push by a contact)."""
        x, y, theta = self.pose
        self.pose = (x + dx_m, y + dy_m, theta)

    def ticks(self):
        """Cumulative encoder counts (left, right), int32-wrapped."""
        n = self.drive.ticks_per_revolution
        counts = np.floor(self.wheel_angle / (2.0 * math.pi) * n)
        return wrap_int32(counts[LEFT]), wrap_int32(counts[RIGHT])
