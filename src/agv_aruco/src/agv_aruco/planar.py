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

from agv_aruco.markers import all_finite

MAP_POINTS = "map_points"        # points fixed in map, unknown pose of the observer's base_link
OBJECT_POINTS = "object_points"  # points fixed on another robot, unknown pose in the observer's base_link


@functools.lru_cache(maxsize=16)
def _base_camera_cached(theta_p_rad, hardware):
    T = T_base_camera(theta_p_rad, hardware)
    T.setflags(write=False)
    T_inv = inv_T(T)
    T_inv.setflags(write=False)
    return T, T_inv


def base_camera(theta_p_rad, hardware):
    """agv_common.device.T_base_camera(theta_p, hardware) (4x4, read-only), cached: one frame asks for
    it about ten times with the same platform angle (hardware is a frozen, hashable dataclass)."""
    try:
        return _base_camera_cached(float(theta_p_rad), hardware)[0]
    except TypeError:              # an unhashable hardware object: no cache
        return T_base_camera(theta_p_rad, hardware)


def camera_base(theta_p_rad, hardware):
    """inv(T_base_camera(theta_p, hardware)) (4x4, read-only), cached with ``base_camera``."""
    try:
        return _base_camera_cached(float(theta_p_rad), hardware)[1]
    except TypeError:
        return inv_T(T_base_camera(theta_p_rad, hardware))


def rms_px(residual):
    """RMS of 2D residuals (N, 2) (or the u and v halves (2N,)), px."""
    r = np.asarray(residual, dtype=float).ravel()
    return math.sqrt(float(r @ r) / max(r.size // 2, 1))


def normalized_points(img_px, K, D):
    """Image points (N, 2) px -> undistorted normalized coordinates (N, 2) (x/z, y/z)."""
    pts = np.asarray(img_px, dtype=np.float64).reshape(-1, 1, 2)
    return cv2.undistortPoints(pts, K, D).reshape(-1, 2)


def pose_linearisation(kind, pose, R_cb, t_cb):
    """The points' camera coordinates as an affine function of their stored coordinates q at ``pose``
    = (x, y, theta), with the derivatives w.r.t. the pose:
    cam = (q - q0) @ C[:3].T + c0, d cam / d theta = (q - q0) @ C[3:].T, d cam / dx = g_x, / dy = g_y.
    Returns (q0 (3,), C (6, 3), c0 (3,), g_x (3,), g_y (3,)).

    ``MAP_POINTS``: b = R(theta)' (P - [x, y, 0]) with pose = observer in map (q0 = [x, y, 0]).
    ``OBJECT_POINTS``: b = R(theta) Q + [x, y, 0] with pose = the object's frame in base_link (q0 = 0).
    In both, cam = R_cb b + t_cb (observer's base_link -> camera).
    """
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    if kind == MAP_POINTS:
        rot = np.array([[[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],       # R(theta)'
                        [[-s, c, 0.0], [-c, -s, 0.0], [0.0, 0.0, 0.0]]])    # its derivative
        C = (R_cb @ rot).reshape(6, 3)
        return np.array([x, y, 0.0]), C, t_cb, -C[:3, 0], -C[:3, 1]
    rot = np.array([[[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],           # R(theta)
                    [[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]]])
    C = (R_cb @ rot).reshape(6, 3)
    return np.zeros(3), C, R_cb[:, 0] * x + R_cb[:, 1] * y + t_cb, R_cb[:, 0], R_cb[:, 1]


def _residual_and_jacobian(kind, pts, pose, R_cb, t_cb, obs, focal):
    """Residuals (2N,) px (u, v of each point) and Jacobian (2N, 3) of the pinhole projection
    (normalized coordinates times ``focal``) of the points at ``pose``."""
    q0, C, c0, g_x, g_y = pose_linearisation(kind, pose, R_cb, t_cb)
    w = (pts - q0) @ C.T                                        # (N, 6): camera coords, d/dtheta
    cam = w[:, :3] + c0
    z = np.where(np.abs(cam[:, 2:]) > 1e-9, cam[:, 2:], 1e-9)  # (N, 1)
    uv = cam[:, :2] / z                                         # (N, 2)
    # d(uv)/dp = (g_xy - uv g_z) / z for the camera-frame derivative g of each parameter p
    J = np.empty((len(pts), 2, 3))
    J[:, :, 0] = g_x[:2] - uv * g_x[2]
    J[:, :, 1] = g_y[:2] - uv * g_y[2]
    J[:, :, 2] = w[:, 3:5] - uv * w[:, 5:]
    J *= (focal / z)[:, :, None]
    return ((uv - obs) * focal).ravel(), J.reshape(-1, 3)


def fit_planar(kind, pts, T_base_camera, img_px, K, D, pose0, iterations, tolerance):
    """Gauss-Newton on pose = (x, y, theta) minimising the reprojection error of ``pts`` (N, 3)
    (see ``pose_linearisation`` for ``kind``) through the camera at ``T_base_camera``.

    Stops after ``iterations`` steps or when a step is below ``tolerance`` (m, m, rad).
    Returns (pose, rms px). Residuals are in px (normalized coordinates times the mean focal length).
    """
    obs = normalized_points(img_px, K, D)
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    R_bc, t_bc = T_base_camera[:3, :3], T_base_camera[:3, 3]
    R_cb = R_bc.T
    t_cb = -(R_cb @ t_bc)
    focal = 0.5 * (K[0, 0] + K[1, 1])
    x = np.array(pose0, dtype=float)
    if not (all_finite(obs) and all_finite(pts) and all_finite(x)):
        return tuple(float(v) for v in x), float("inf")       # NaN input: a fit nobody will choose
    for _ in range(iterations):
        r, J = _residual_and_jacobian(kind, pts, x, R_cb, t_cb, obs, focal)
        delta = _gauss_newton_step(J, r)
        if delta is None:                     # singular or non-finite normal equations (degenerate points)
            return (float(x[0]), float(x[1]), wrap_angle(float(x[2]))), float("inf")
        x += delta
        r = r + J @ delta                     # residual at the new pose, to first order
        if float(np.abs(delta).max()) < tolerance:     # m, m, rad
            break
    return (float(x[0]), float(x[1]), wrap_angle(float(x[2]))), rms_px(r)


def planar_information(kind, pts, T_base_camera, img_px, K, D, pose):
    """J'J (3, 3) [px^2 / (m, m, rad)^2] of the reprojection residuals of ``fit_planar`` at ``pose``:
    sigma_px^2 inv(J'J) is the covariance of (x, y, theta) for independent corner errors of sigma_px."""
    obs = normalized_points(img_px, K, D)
    pts = np.asarray(pts, dtype=float).reshape(-1, 3)
    R_cb = T_base_camera[:3, :3].T
    t_cb = -(R_cb @ T_base_camera[:3, 3])
    _, J = _residual_and_jacobian(kind, pts, np.asarray(pose, dtype=float), R_cb, t_cb, obs, 0.5 * (K[0, 0] + K[1, 1]))
    return J.T @ J


def _gauss_newton_step(J, r):
    """delta = -(J'J)^-1 J' r (3,), or None when the system is singular or not finite (cv2.solve's
    LU on the 3x3 normal equations: np.linalg.solve costs twice as much on so small a system)."""
    A = J.T @ J
    A.flat[::4] += 1e-9
    ok, delta = cv2.solve(A, -(J.T @ r).reshape(3, 1), flags=cv2.DECOMP_LU)   # NaN in A or b: NaN delta
    if not ok:
        return None
    delta = delta.reshape(3)
    return delta if all_finite(delta) else None
