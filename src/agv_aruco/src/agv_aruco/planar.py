"""Planar (x, y, theta) pose fits by reprojection error (beyond the paper).

Robots stand on the floor, so the camera's height and tilt and an observed device's height are
known: only a planar pose is unknown. Fitting those 3 numbers to the corners instead of a free
6-DOF pose removes the tilt/depth ambiguity of small, far markers.
"""
import cv2
import numpy as np

from agv_common.angles import wrap_angle
from agv_common.transforms import T_from_pose2d, inv_T

STEPS = np.array([1e-4, 1e-4, 1e-5])   # finite-difference steps of (x m, y m, theta rad)


def project_points(T_cam_obj, pts_obj, K, D):
    """Pixels (N, 2) of points (N, 3) of a frame posed at T_cam_obj (4x4) in the camera."""
    rvec, _ = cv2.Rodrigues(np.ascontiguousarray(T_cam_obj[:3, :3]))
    out, _ = cv2.projectPoints(np.asarray(pts_obj, dtype=float), rvec, T_cam_obj[:3, 3], K, D)
    return out.reshape(-1, 2)


def rms_px(residual):
    """RMS of 2D residuals (N, 2), px."""
    return float(np.sqrt(np.mean(np.sum(np.asarray(residual).reshape(-1, 2) ** 2, axis=1))))


def fit_planar(T_cam_of_pose, pts_obj, img_px, K, D, pose0, iterations):
    """Gauss-Newton on pose = (x, y, theta): minimise |project(T_cam_of_pose(pose), pts) - img|^2.

    ``T_cam_of_pose`` maps a planar pose to the 4x4 of the object frame in the camera.
    Returns (pose, rms px).
    """
    img = np.asarray(img_px, dtype=float).reshape(-1, 2)
    x = np.array(pose0, dtype=float)

    def residual(p):
        return (project_points(T_cam_of_pose(p), pts_obj, K, D) - img).ravel()

    for _ in range(iterations):
        r0 = residual(x)
        J = np.column_stack([(residual(x + dx) - r0) / h for dx, h in zip(np.diag(STEPS), STEPS)])
        delta, *_ = np.linalg.lstsq(J, -r0, rcond=None)
        x += delta
        if np.max(np.abs(delta)) < 1e-7:
            break
    return (float(x[0]), float(x[1]), wrap_angle(float(x[2]))), rms_px(residual(x))


def camera_from_map_pose(T_base_camera):
    """Object in map, unknown pose of the observer's base_link in map: T_cam_map(pose)."""
    return lambda pose: inv_T(T_from_pose2d(pose) @ T_base_camera)


def camera_from_relative_pose(T_base_camera):
    """Object = another robot's base_link at an unknown pose in the observer's base_link."""
    T_cam_base = inv_T(T_base_camera)
    return lambda pose: T_cam_base @ T_from_pose2d(pose)
