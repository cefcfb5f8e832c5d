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
    """Points (N, 3) in the observer's base_link and their derivatives w.r.t. pose = (x, y, theta),
    as three (N, 3) or (3,) arrays (d/dx, d/dy, d/dtheta; z never changes).

    ``MAP_POINTS``: b = R(theta)' (P - [x, y, 0]) with pose = observer in map.
    ``OBJECT_POINTS``: b = R(theta) Q + [x, y, 0] with pose = the object's frame in base_link.
    """
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    if kind == MAP_POINTS:
        px, py = pts[:, 0] - x, pts[:, 1] - y
        bx, by = c * px + s * py, -s * px + c * py
        b = np.column_stack([bx, by, pts[:, 2]])
        d_theta = np.column_stack([by, -bx, np.zeros(len(pts))])
        return b, np.array([-c, s, 0.0]), np.array([-s, -c, 0.0]), d_theta
    qx, qy = pts[:, 0], pts[:, 1]
    rx, ry = c * qx - s * qy, s * qx + c * qy
    b = np.column_stack([rx + x, ry + y, pts[:, 2]])
    d_theta = np.column_stack([-ry, rx, np.zeros(len(pts))])
    return b, np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), d_theta


def _residual_and_jacobian(kind, pts, pose, R_cb, t_cb, obs, focal):
    """Residuals (2N,) px and Jacobian (2N, 3) of the pinhole projection (normalized coordinates
    times ``focal``) of the points at ``pose``."""
    b, d_x, d_y, d_th = points_in_base(kind, pts, pose)
    cam = b @ R_cb.T + t_cb                       # camera frame
    z = np.where(np.abs(cam[:, 2]) > 1e-9, cam[:, 2], 1e-9)
    u, v = cam[:, 0] / z, cam[:, 1] / z
    r = np.column_stack([u - obs[:, 0], v - obs[:, 1]]) * focal
    dx, dy, dth = R_cb @ d_x, R_cb @ d_y, d_th @ R_cb.T             # (3,), (3,), (N, 3)
    J = np.empty((len(pts), 2, 3))
    J[:, 0, 0], J[:, 1, 0] = dx[0] - u * dx[2], dx[1] - v * dx[2]
    J[:, 0, 1], J[:, 1, 1] = dy[0] - u * dy[2], dy[1] - v * dy[2]
    J[:, 0, 2], J[:, 1, 2] = dth[:, 0] - u * dth[:, 2], dth[:, 1] - v * dth[:, 2]
    J *= (focal / z)[:, None, None]
    return r.ravel(), J.reshape(-1, 3)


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
