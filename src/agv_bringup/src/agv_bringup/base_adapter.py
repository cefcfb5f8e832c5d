"""Any ROS base driver -> the EKF's wheel_ticks (ROS-free core of the base_adapter node).

The EKF consumes cumulative encoder ticks (agv_msgs/WheelTicks, INTERFACES.md "Base driver
contract"). The two most common outputs of a ROS base driver are turned into them:
- ``joint_state``: sensor_msgs/JointState with the two wheel joints' positions (rad, cumulative);
- ``odometry``: nav_msgs/Odometry with the body twist (v m/s, omega rad/s), integrated into the
  wheel angles with the differential-drive geometry of robot.yaml (SPEC Eq. 42 inverted).
ticks = round(angle / 2 pi x ticks_per_revolution) (SPEC Eq. 37 inverted), wrapped like an int32.
"""
import math

INT32 = 2 ** 32


def wrap_int32(value):
    return (int(value) + 2 ** 31) % INT32 - 2 ** 31


def ticks_from_angle(angle_rad, ticks_per_revolution):
    """Cumulative ticks of a wheel turned ``angle_rad`` from zero (SPEC Eq. 37 inverted)."""
    return wrap_int32(round(angle_rad / (2.0 * math.pi) * ticks_per_revolution))


class TwistIntegrator:
    """Wheel angles (rad) of a differential drive from its body twist over time (Eq. 42 inverted).

    ``step(t_s, v, omega)`` uses the previous twist over the interval since the previous call
    (zero-order hold, as the base reported it); out-of-order or non-finite input returns a reason
    string and changes nothing."""

    def __init__(self, wheel_radius_m, wheel_separation_m, max_gap_s):
        self.r_m = wheel_radius_m
        self.half_l_m = wheel_separation_m / 2.0
        self.max_gap_s = max_gap_s
        self.left_rad = 0.0
        self.right_rad = 0.0
        self._last = None          # (t_s, v, omega)

    def step(self, t_s, v_m_s, omega_rad_s):
        if not all(math.isfinite(x) for x in (t_s, v_m_s, omega_rad_s)):
            return "non-finite odometry twist or stamp"
        if self._last is not None:
            t0, v0, w0 = self._last
            dt = t_s - t0
            if dt <= 0.0:
                return "odometry stamp %.3f s not after the previous %.3f s" % (t_s, t0)
            if dt <= self.max_gap_s:      # a longer gap: the base was silent; do not invent motion
                self.left_rad += (v0 - w0 * self.half_l_m) / self.r_m * dt
                self.right_rad += (v0 + w0 * self.half_l_m) / self.r_m * dt
        self._last = (t_s, v_m_s, omega_rad_s)
        return None


def joint_positions(names, positions, left_joint, right_joint):
    """(left_rad, right_rad) from a JointState's names/positions, or a reason string."""
    try:
        left, right = positions[list(names).index(left_joint)], positions[list(names).index(right_joint)]
    except (ValueError, IndexError):
        return "joint_states without positions of '%s' and '%s'" % (left_joint, right_joint)
    if not (math.isfinite(left) and math.isfinite(right)):
        return "non-finite wheel position"
    return (float(left), float(right))
