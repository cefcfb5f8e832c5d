"""Motion and measurement models of the EKF (SPEC Sec. 7, paper Sec. 5), plain numpy.

State (Eq. 24): ``x = [x, y, theta, v, omega]`` in map, shape (5,), [m, m, rad, m/s, rad/s].
"""
import math

import numpy as np

from agv_common.angles import wrap_angle

X, Y, THETA, V, OMEGA = range(5)
STATE_DIM = 5

INT32_RANGE = 2 ** 32
INT32_HALF = 2 ** 31

#: Eq. 43: the encoders measure [v, omega], rows 4 and 5 of the identity.
H_ENCODER = np.eye(STATE_DIM)[[V, OMEGA]]
#: Eqs. 46-47: a landmark fix measures [x, y, theta], rows 1-3 of the identity.
H_LANDMARK = np.eye(STATE_DIM)[[X, Y, THETA]]


def unicycle_step(x, dt_s):
    """Eq. 25: x += dt v cos(theta); y += dt v sin(theta); theta += dt omega; v, omega constant.

    ``x`` shape (5,); returns a new state with theta wrapped to (-pi, pi].
    """
    out = np.array(x, dtype=float)
    out[X] += dt_s * x[V] * math.cos(x[THETA])
    out[Y] += dt_s * x[V] * math.sin(x[THETA])
    out[THETA] = wrap_angle(x[THETA] + dt_s * x[OMEGA])
    return out


def unicycle_jacobian(x, dt_s):
    """Eqs. 30-31: F = d(unicycle_step)/dx at ``x``, shape (5, 5)."""
    F = np.eye(STATE_DIM)
    c, s = math.cos(x[THETA]), math.sin(x[THETA])
    F[X, THETA] = -dt_s * x[V] * s
    F[X, V] = dt_s * c
    F[Y, THETA] = dt_s * x[V] * c
    F[Y, V] = dt_s * s
    F[THETA, OMEGA] = dt_s
    return F


def process_noise(density, dt_s):
    """Eq. 32: Q = diag(density) * dt, density in units^2/s (config process_noise_density)."""
    return np.diag(np.asarray(density, dtype=float) * dt_s)


def encoder_h(x):
    """Eq. 43: predicted encoder measurement [v, omega] of state ``x``."""
    return np.array([x[V], x[OMEGA]], dtype=float)


def landmark_h(x):
    """Eqs. 46-47: predicted landmark measurement [x, y, theta] of state ``x``."""
    return np.array([x[X], x[Y], x[THETA]], dtype=float)


def encoder_jacobian(_x):
    """Eq. 43: H of the encoder measurement (constant)."""
    return H_ENCODER


def landmark_jacobian(_x):
    """Eq. 47: H of the landmark measurement (constant)."""
    return H_LANDMARK


def landmark_residual(z, hx):
    """Landmark innovation z - h(x) with the heading difference wrapped to (-pi, pi] (Eq. 35)."""
    y = np.subtract(z, hx)
    y[2] = wrap_angle(y[2])
    return y


def tick_delta(previous, current):
    """Signed difference of two cumulative int32 tick counters, correct across wrap-around."""
    delta = (int(current) - int(previous)) % INT32_RANGE
    return delta - INT32_RANGE if delta >= INT32_HALF else delta


def wheel_angular_speed(delta_ticks, ticks_per_revolution, dt_s):
    """Eqs. 37-40: w = 2 pi (n - n_prev) / (N_ticks dt), rad/s."""
    return 2.0 * math.pi * delta_ticks / (ticks_per_revolution * dt_s)


def body_velocity(w_left_rad_s, w_right_rad_s, wheel_radius_m, wheel_separation_m):
    """Eqs. 41-42: v_wheel = r_w w; v = (v_R + v_L) / 2; omega = (v_R - v_L) / L -> (v m/s, omega rad/s)."""
    v_left = wheel_radius_m * w_left_rad_s
    v_right = wheel_radius_m * w_right_rad_s
    return 0.5 * (v_right + v_left), (v_right - v_left) / wheel_separation_m


def max_tick_step(drive, dt_s, margin, slack_ticks):
    """Largest tick change one wheel can make in ``dt_s`` at ``margin`` times its speed limit (ticks)."""
    wheel_travel_m = margin * drive.max_wheel_speed_m_s * dt_s
    return wheel_travel_m / (2.0 * math.pi * drive.wheel_radius_m) * drive.ticks_per_revolution + slack_ticks


def max_tick_deviation(drive, dt_s, gap_s, speed_ticks_s, margin, slack_ticks, stamp_jitter_s):
    """Largest difference (ticks) between one wheel's step over ``dt_s`` and the step its previous speed
    ``speed_ticks_s`` (ticks/s, of an interval whose centre lies ``gap_s`` before this one's) predicts:
    ``margin`` times the acceleration limit over ``gap_s``, plus ``slack_ticks`` (quantisation of both
    steps) and the stamp jitter at that speed (two stamps, each off by up to ``stamp_jitter_s``)."""
    ticks_per_m = drive.ticks_per_revolution / (2.0 * math.pi * drive.wheel_radius_m)
    accel_ticks = margin * drive.max_wheel_accel_m_s2 * gap_s * dt_s * ticks_per_m
    return accel_ticks + slack_ticks + 2.0 * stamp_jitter_s * abs(speed_ticks_s)


def dead_reckon(pose, v_m_s, omega_rad_s, dt_s):
    """Eq. 25 on a pose alone (encoder-only odometry): (x, y, theta) advanced by (v, omega) for dt."""
    x, y, theta = pose
    return (x + dt_s * v_m_s * math.cos(theta), y + dt_s * v_m_s * math.sin(theta),
            wrap_angle(theta + dt_s * omega_rad_s))
