"""Angle helpers (SPEC Sec. 1: angles wrapped to (-pi, pi] after every step that can leave it)."""
import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle_rad):
    """Wrap an angle (scalar or array) to (-pi, pi], rad."""
    if np.ndim(angle_rad) == 0:
        wrapped = math.fmod(float(angle_rad) + math.pi, TWO_PI)
        if wrapped <= 0.0:
            wrapped += TWO_PI
        return wrapped - math.pi
    angles = np.asarray(angle_rad, dtype=float)
    wrapped = np.fmod(angles + math.pi, TWO_PI)
    wrapped = np.where(wrapped <= 0.0, wrapped + TWO_PI, wrapped)
    return wrapped - math.pi


def angle_diff(a_rad, b_rad):
    """Smallest signed difference a - b, wrapped to (-pi, pi], rad (scalars or arrays)."""
    return wrap_angle(np.subtract(a_rad, b_rad))
