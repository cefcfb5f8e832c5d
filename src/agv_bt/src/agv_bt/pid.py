"""The rotating platform's PID (SPEC Sec. 8, paper Sec. 6.1, Eqs. 48-49), no ROS.

The set point is a bearing of 0: the camera looks at the middle of the tracked device's markers.
With ``bearing = atan2(x_bar, z_bar)`` of the device centre in the camera frame (x right, z
forward) the error is ``e = 0 - bearing`` (a device on the right, bearing > 0, asks for a
clockwise turn, u < 0), and the new goal is ``theta_p_goal = theta_p + u`` clamped to the servo
range (clamped, never wrapped: SPEC Sec. 2).

Timing: the camera (15 Hz) and the tree (10 Hz) run at different rates and the platform turns
at servo speed while an image is on its way. So the controller runs once per *new* detection
(a repeated stamp returns the previous goal: the same image is never counted twice), and
``theta_p`` is the platform angle at the image's stamp, so ``theta_p + u`` is an absolute goal
that does not grow while the servo is still travelling. Anti-windup: the integral of e dt is
kept inside +-``integral_limit_rad_s``; it is advanced only while |e| < ``integral_band_rad``
(during a large slew the servo's speed limit, not the gain, sets the pace: integrating then would
only wind up and overshoot) and not while the output is pinned at a servo limit in the direction
e pushes.
"""
import math

from agv_common.angles import wrap_angle


def clamp(value, lo, hi):
    """``value`` limited to [lo, hi]."""
    return min(max(value, lo), hi)


class PlatformPid:
    """PID of SPEC Sec. 8 producing goal platform angles (rad) inside [min_rad, max_rad]."""

    def __init__(self, gains, min_rad, max_rad):
        if not min_rad < max_rad:
            raise ValueError("servo limits must satisfy min < max, got %r, %r" % (min_rad, max_rad))
        self.gains = gains
        self.min_rad = min_rad
        self.max_rad = max_rad
        self.reset()

    def reset(self):
        """Forget the integral, the last error and the last stamp (a new target or a gap)."""
        self.integral_rad_s = 0.0
        self.last_error_rad = None
        self.last_stamp_s = None
        self.last_goal_rad = None

    def update(self, bearing_rad, theta_p_rad, stamp_s):
        """Goal platform angle (rad) for a detection with ``bearing_rad`` taken at ``stamp_s`` (s).

        ``theta_p_rad`` is the platform angle when the image was taken. Eq.: e = 0 - bearing;
        u = kp e + ki sum(e dt) + kd (e - e_prev)/dt; goal = clamp(theta_p + u).
        A stamp not newer than the previous one returns the previous goal unchanged.
        """
        if self.last_stamp_s is not None and stamp_s <= self.last_stamp_s and self.last_goal_rad is not None:
            return self.last_goal_rad
        error = wrap_angle(0.0 - bearing_rad)
        dt = None if self.last_stamp_s is None else stamp_s - self.last_stamp_s
        if dt is not None and dt > self.gains.max_dt_s:
            self.reset()
            dt = None
        derivative = 0.0 if dt is None else (error - self.last_error_rad) / dt
        integral = self.integral_rad_s
        if dt is not None and abs(error) < self.gains.integral_band_rad:
            integral = clamp(integral + error * dt, -self.gains.integral_limit_rad_s, self.gains.integral_limit_rad_s)
        goal = self._goal(theta_p_rad, error, integral, derivative)
        if not self._pushes_into_limit(goal, error):
            self.integral_rad_s = integral
        else:  # anti-windup: keep the old integral while saturated in the direction of e
            goal = self._goal(theta_p_rad, error, self.integral_rad_s, derivative)
        self.last_error_rad = error
        self.last_stamp_s = stamp_s
        self.last_goal_rad = goal
        return goal

    def _goal(self, theta_p_rad, error, integral, derivative):
        g = self.gains
        u = g.kp * error + g.ki * integral + g.kd * derivative
        return clamp(theta_p_rad + u, self.min_rad, self.max_rad)

    def _pushes_into_limit(self, goal, error):
        at_max = goal >= self.max_rad and error > 0.0
        at_min = goal <= self.min_rad and error < 0.0
        return at_max or at_min


def servo_limits_rad(servo, margin_rad=0.0):
    """(min, max) platform angle in rad of ``agv_common.config.Servo``, ``margin_rad`` inside."""
    lo = math.radians(servo.min_angle_deg) + margin_rad
    hi = math.radians(servo.max_angle_deg) - margin_rad
    if not lo < hi:
        raise ValueError("servo margin %r leaves no range" % margin_rad)
    return lo, hi
