"""Tracking of the virtual robot with APF avoidance (SPEC Sec. 10, paper Sec. 6.3, Eqs. 54-63;
Canudas de Wit et al. 1994, Kowalczyk et al. 2012).

Poses (x_m, y_m, theta_rad) in map; velocities in m/s and rad/s.
"""
import math
from dataclasses import dataclass

from agv_common.angles import wrap_angle


@dataclass(frozen=True)
class TrackingError:
    """Eqs. 54-59: E in the robot frame (e_x_m, e_y_m, e_theta_rad)."""
    e_x_m: float
    e_y_m: float
    e_theta_rad: float


def sinc(a_rad):
    """sin(a)/a with sinc(0) = 1 (Eq. 61)."""
    if abs(a_rad) < 1e-6:
        return 1.0 - a_rad * a_rad / 6.0
    return math.sin(a_rad) / a_rad


def limit_norm(x, y, max_norm):
    """(x, y) scaled down to length ``max_norm`` if longer (direction kept)."""
    norm = math.hypot(x, y)
    if norm <= max_norm:
        return x, y
    return x * max_norm / norm, y * max_norm / norm


def tracking_error(virtual_pose, robot_pose, apf_gradient=(0.0, 0.0), max_position_error_m=math.inf):
    """Eqs. 54-59.

    p = q_virtual - q_robot (Eq. 54); P = [p_x - sum dV/dx, p_y - sum dV/dy, p_theta] (Eq. 56-58);
    E_x = cos(th) P_x + sin(th) P_y, E_y = -sin(th) P_x + cos(th) P_y, E_th = wrap(P_theta) (Eq. 59),
    th = the robot's estimated heading. The APF does not change the heading error.
    Beyond the paper: the position part of p is limited to ``max_position_error_m`` (direction
    kept) before the APF is subtracted, so a saturated APF gradient larger than it always wins
    near l = r, however far the virtual robot has gone.
    """
    p_x, p_y = limit_norm(virtual_pose[0] - robot_pose[0], virtual_pose[1] - robot_pose[1], max_position_error_m)
    p_x -= apf_gradient[0]
    p_y -= apf_gradient[1]
    c, s = math.cos(robot_pose[2]), math.sin(robot_pose[2])
    return TrackingError(c * p_x + s * p_y, -s * p_x + c * p_y, wrap_angle(virtual_pose[2] - robot_pose[2]))


def tracking_law(error, v_d_m_s, omega_d_rad_s, k1, k2, k3):
    """Eqs. 60-63: v = v_d cos(E_th) + k1 E_x; omega = omega_d + k2 v_d sinc(E_th) E_y + k3 E_th.

    Gains k1 (1/s), k2 (1/m^2), k3 (1/s), all > 0. Returns (v_m_s, omega_rad_s), unsaturated.
    """
    e_th = error.e_theta_rad
    v = v_d_m_s * math.cos(e_th) + k1 * error.e_x_m
    omega = omega_d_rad_s + k2 * v_d_m_s * sinc(e_th) * error.e_y_m + k3 * e_th
    return v, omega


def scale_velocity(v_m_s, omega_rad_s, max_v_m_s, max_omega_rad_s, max_wheel_speed_m_s=math.inf,
                   wheel_separation_m=0.0):
    """Scale (v, omega) by one factor so that |v| <= max_v and |omega| <= max_omega (SPEC Sec. 10),
    and each wheel's rim speed |v| + |omega| L / 2 (inverse of Eq. 42) <= max_wheel_speed.

    Keeps omega / v, i.e. the turning radius of the commanded arc, unlike clipping each one (or
    letting the motor driver clip one wheel).
    """
    wheel = abs(v_m_s) + abs(omega_rad_s) * wheel_separation_m / 2.0
    factor = max(abs(v_m_s) / max_v_m_s, abs(omega_rad_s) / max_omega_rad_s, wheel / max_wheel_speed_m_s, 1.0)
    return v_m_s / factor, omega_rad_s / factor


def posture_law(p_x_m, p_y_m, robot_theta_rad, goal_theta_rad, gamma, k_alpha, h):
    """Point stabilisation to a goal pose (Aicardi, Casalino, Bicchi, Balestrino 1995), used once the
    virtual robot has ended (beyond the paper, issue 15): Eqs. 60-61 with v_d = 0 reduce to
    v = k1 E_x, omega = k3 E_th, which never corrects a lateral error.

    (p_x_m, p_y_m): vector from the robot to the goal in map (Eq. 56's P: the APF already
    subtracted); e = |p|, alpha = direction of p - robot heading, theta = direction of p - goal
    heading (both wrapped). v = gamma e cos(alpha); omega = k_alpha alpha + gamma (cos(alpha)
    sin(alpha) / alpha) (alpha + h theta). With gamma, k_alpha, h > 0, e, alpha and theta go to 0
    (the robot arrives along the goal heading) and de/dt = -gamma e cos^2(alpha) <= 0: the distance
    to the goal never grows. Undefined at e = 0: the caller holds with Eqs. 60-61 inside a small radius.
    Returns (v_m_s, omega_rad_s), unsaturated.
    """
    e = math.hypot(p_x_m, p_y_m)
    direction = math.atan2(p_y_m, p_x_m)
    alpha = wrap_angle(direction - robot_theta_rad)
    theta = wrap_angle(direction - goal_theta_rad)
    v = gamma * e * math.cos(alpha)
    omega = k_alpha * alpha + gamma * math.cos(alpha) * sinc(alpha) * (alpha + h * theta)
    return v, omega
