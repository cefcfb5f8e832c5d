"""Wheel odometry calibration: wheel radii and separation from encoder increments against an
external pose reference (OptiTrack, or the simulator's truth), by linear least squares (no ROS).

Over each window of ``window_s`` the encoders turn the wheels by phi_l, phi_r (rad, from the
tick increments and ticks_per_revolution) while the reference moves the base by the arc length
ds and the heading change dtheta. Eqs. 37-42 with per-wheel radii r_l, r_r and separation L:

    ds     = (r_l phi_l + r_r phi_r) / 2
    dtheta = (r_r phi_r - r_l phi_l) / L        i.e.  r_r phi_r - r_l phi_l - L dtheta = 0

Both are linear in p = (r_l, r_r, L); all windows are stacked and solved at once (the second row
weighted ``rotation_weight``: it is in metres of wheel travel too). ds is the reference's
displacement projected on the window's mid heading, divided by sinc(dtheta / 2) (a chord of a
constant-curvature arc points at the mid heading and is that much shorter than the arc).
The radii are effective rolling radii: the mean slip is in them, which is what odometry needs.
Any path with both wheels turning at different ratios (turns of both signs, straight runs)
identifies all three; a straight run alone only r_l + r_r.
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common.angles import wrap_angle


class CalibrationError(ValueError):
    """The data cannot determine the parameters (too short, no turning, no reference)."""


@dataclass(frozen=True)
class OdometryCalibration:
    wheel_radius_left_m: float
    wheel_radius_right_m: float
    wheel_separation_m: float
    std: tuple                   # 1-sigma of (r_l, r_r, L) from the residuals, m
    windows: int                 # windows used
    rms_residual_m: float

    @property
    def wheel_radius_m(self):
        """The mean radius, robot.yaml's single ``drive.wheel_radius_m``."""
        return 0.5 * (self.wheel_radius_left_m + self.wheel_radius_right_m)


def unwrap_ticks(counts):
    """Cumulative int32-wrapped counter readings -> monotonic int64 counts (differences wrapped)."""
    counts = np.asarray(counts, dtype=np.int64)
    steps = (np.diff(counts) + 2 ** 31) % 2 ** 32 - 2 ** 31
    return np.concatenate([[0], np.cumsum(steps)]) + counts[0]


def _interp_pose(truth, t):
    """Reference poses (x, y, theta) at times t, linear in x, y and the unwrapped heading."""
    tt = truth[:, 0]
    theta = np.unwrap(truth[:, 3])
    return np.column_stack([np.interp(t, tt, truth[:, 1]), np.interp(t, tt, truth[:, 2]), np.interp(t, tt, theta)])


def window_increments(ticks, truth, ticks_per_revolution, window_s=0.5):
    """Per window: (phi_l, phi_r, ds, dtheta). ``ticks``: (N, 3) rows (t, left, right) of the
    cumulative counters; ``truth``: (M, 4) rows (t, x, y, theta) of base_link in map."""
    ticks, truth = np.asarray(ticks, dtype=float), np.asarray(truth, dtype=float)
    if len(ticks) < 3 or len(truth) < 3:
        raise CalibrationError("need encoder ticks and reference poses (got %d and %d)" % (len(ticks), len(truth)))
    t = ticks[:, 0]
    inside = (t >= truth[0, 0]) & (t <= truth[-1, 0])
    t = t[inside]
    left, right = unwrap_ticks(ticks[inside, 1]), unwrap_ticks(ticks[inside, 2])
    edges = [0]
    for i in range(1, len(t)):
        if t[i] - t[edges[-1]] >= window_s:
            edges.append(i)
    if len(edges) < 4:
        raise CalibrationError("the ticks overlap the reference for only %.1f s" % (t[-1] - t[0] if len(t) else 0.0))
    edges = np.array(edges)
    pose = _interp_pose(truth, t[edges])
    rad_per_tick = 2.0 * math.pi / ticks_per_revolution
    phi_l, phi_r = np.diff(left[edges]) * rad_per_tick, np.diff(right[edges]) * rad_per_tick
    dtheta = np.diff(pose[:, 2])
    mid = pose[:-1, 2] + dtheta / 2.0
    chord = np.diff(pose[:, 0]) * np.cos(mid) + np.diff(pose[:, 1]) * np.sin(mid)
    ds = chord / np.sinc(dtheta / (2.0 * math.pi))          # np.sinc(x) = sin(pi x) / (pi x)
    return np.column_stack([phi_l, phi_r, ds, [wrap_angle(v) for v in dtheta]])


def fit_odometry(ticks, truth, ticks_per_revolution, window_s=0.5, rotation_weight=0.5):
    """OdometryCalibration from encoder ticks and reference poses (see the module docstring)."""
    inc = window_increments(ticks, truth, ticks_per_revolution, window_s)
    phi_l, phi_r, ds, dtheta = inc.T
    moving = (np.abs(phi_l) + np.abs(phi_r)) > 1e-6
    phi_l, phi_r, ds, dtheta = phi_l[moving], phi_r[moving], ds[moving], dtheta[moving]
    if len(ds) < 6:
        raise CalibrationError("the wheels turned in only %d windows" % len(ds))
    ratio = np.where(np.abs(phi_l) + np.abs(phi_r) > 0, (phi_r - phi_l) / (np.abs(phi_l) + np.abs(phi_r)), 0.0)
    if np.ptp(ratio) < 0.05:
        raise CalibrationError("the path never turned (or only turned): the wheel radii are not separable")
    w = rotation_weight
    A = np.vstack([np.column_stack([0.5 * phi_l, 0.5 * phi_r, np.zeros_like(ds)]),
                   w * np.column_stack([-phi_l, phi_r, -dtheta])])
    b = np.concatenate([ds, np.zeros_like(ds)])
    p, _, rank, _ = np.linalg.lstsq(A, b, rcond=None)
    if rank < 3:
        raise CalibrationError("the path does not determine radii and separation (rank %d)" % rank)
    residual = b - A @ p
    dof = max(len(b) - 3, 1)
    sigma2 = float(residual @ residual) / dof
    cov = sigma2 * np.linalg.inv(A.T @ A)
    return OdometryCalibration(float(p[0]), float(p[1]), float(p[2]), tuple(float(v) for v in np.sqrt(np.diag(cov))),
                               int(len(ds)), math.sqrt(sigma2))
