"""Planar (x, y, theta) pose fits by reprojection error (beyond the paper).

Robots stand on the floor, so the camera's height and tilt and an observed device's height are
known: only a planar pose is unknown. Fitting those 3 numbers to the corners instead of a free
6-DOF pose removes the tilt/depth ambiguity of small, far markers. Gauss-Newton with the
analytic Jacobian of the pinhole projection; the image points are undistorted once.
"""
import functools
import math

import cv2
import numpy as np

from agv_common.angles import wrap_angle
from agv_common.device import T_base_camera
from agv_common.transforms import inv_T

MAP_POINTS = "map_points"        # points fixed in map, unknown pose of the observer's base_link
OBJECT_POINTS = "object_points"  # points fixed on another robot, unknown pose in the observer's base_link


@functools.lru_cache(maxsize=16)
def _base_camera_cached(theta_p_rad, hardware):
    T = T_base_camera(theta_p_rad, hardware)
    T.setflags(write=False)
    return T


def base_camera(theta_p_rad, hardware):
    """agv_common.device.T_base_camera(theta_p, hardware) (4x4, read-only), cached: one frame asks for
    it about ten times with the same platform angle (hardware is a frozen, hashable dataclass)."""
    try:
        return _base_camera_cached(float(theta_p_rad), hardware)
    except TypeError:              # an unhashable hardware object: no cache
        return T_base_camera(theta_p_rad, hardware)


def rms_px(residual):
    """RMS of 2D residuals (N, 2), px."""
    return float(np.sqrt(np.mean(np.sum(np.asarray(residual).reshape(-1, 2) ** 2, axis=1))))


def normalized_points(img_px, K, D):
    """Image points (N, 2) px -> undistorted normalized coordinates (N, 2) (x/z, y/z)."""
    pts = np.asarray(img_px, dtype=np.float64).reshape(-1, 1, 2)
    return cv2.undistortPoints(pts, K, D).reshape(-1, 2)


def points_in_base(kind, pts, pose):
    """Points (N, 3) in the observer's base_link and their derivatives (N, 3, 3) w.r.t. pose.

    ``MAP_POINTS``: b = R(theta)' (P - [x, y, 0]) with pose = observer in map.
    ``OBJECT_POINTS``: b = R(theta) Q + [x, y, 0] with pose = the object's frame in base_link.
    """
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    n = len(pts)
    d = np.zeros((n, 3, 3))
    if kind == MAP_POINTS:
        px, py = pts[:, 0] - x, pts[:, 1] - y
        b = np.column_stack([c * px + s * py, -s * px + c * py, pts[:, 2]])
        d[:, 0, 0], d[:, 1, 0] = -c, s                       # d/dx
        d[:, 0, 1], d[:, 1, 1] = -s, -c                      # d/dy
        d[:, 0, 2], d[:, 1, 2] = -s * px + c * py, -c * px - s * py
        return b, d
    qx, qy = pts[:, 0], pts[:, 1]
    b = np.column_stack([c * qx - s * qy + x, s * qx + c * qy + y, pts[:, 2]])
    d[:, 0, 0], d[:, 1, 1] = 1.0, 1.0
    d[:, 0, 2], d[:, 1, 2] = -s * qx - c * qy, c * qx - s * qy
    return b, d


def _residual_and_jacobian(kind, pts, pose, R_cb, t_cb, obs, focal):
    b, db = points_in_base(kind, pts, pose)
    cam = b @ R_cb.T + t_cb                       # camera frame
    dcam = np.einsum("ij,njk->nik", R_cb, db)     # (N, 3, 3)
    z = np.where(np.abs(cam[:, 2]) > 1e-9, cam[:, 2], 1e-9)
    u, v = cam[:, 0] / z, cam[:, 1] / z
    r = (np.column_stack([u, v]) - obs) * focal
    J = np.empty((len(pts), 2, 3))
    J[:, 0, :] = (dcam[:, 0, :] - u[:, None] * dcam[:, 2, :]) / z[:, None]
    J[:, 1, :] = (dcam[:, 1, :] - v[:, None] * dcam[:, 2, :]) / z[:, None]
    return r.ravel(), J.reshape(-1, 3) * focal


def fit_planar(kind, pts, T_base_camera, img_px, K, D, pose0, iterations, tolerance):
    """Gauss-Newton on pose = (x, y, theta) minimising the reprojection error of ``pts`` (N, 3)
    (see ``points_in_base`` for ``kind``) through the camera at ``T_base_camera``.

    Stops after ``iterations`` steps or when a step is below ``tolerance`` (m, m, rad).
    Returns (pose, rms px). Residuals are in px (normalized coordinates times the mean focal length).
    """
    obs = normalized_points(img_px, K, D)
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    T_cb = inv_T(T_base_camera)
    R_cb, t_cb = T_cb[:3, :3], T_cb[:3, 3]
    focal = 0.5 * (K[0, 0] + K[1, 1])
    x = np.array(pose0, dtype=float)
    if not (np.all(np.isfinite(obs)) and np.all(np.isfinite(pts)) and np.all(np.isfinite(x))):
        return tuple(float(v) for v in x), float("inf")       # NaN input: a fit nobody will choose
    for _ in range(iterations):
        r, J = _residual_and_jacobian(kind, pts, x, R_cb, t_cb, obs, focal)
        delta = _gauss_newton_step(J, r)
        if delta is None:                     # singular or non-finite normal equations (degenerate points)
            return (float(x[0]), float(x[1]), wrap_angle(float(x[2]))), float("inf")
        x += delta
        r = r + J @ delta                     # residual at the new pose, to first order
        if np.max(np.abs(delta)) < tolerance:     # m, m, rad
            break
    return (float(x[0]), float(x[1]), wrap_angle(float(x[2]))), rms_px(r)


def _gauss_newton_step(J, r):
    """delta = -(J'J)^-1 J' r (3,), or None when the system is singular or not finite."""
    A, b = J.T @ J + 1e-9 * np.eye(3), -J.T @ r
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        return None
    try:
        delta = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return None
    return delta if np.all(np.isfinite(delta)) else None
