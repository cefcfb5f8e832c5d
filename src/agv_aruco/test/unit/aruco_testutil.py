"""Helpers of agv_aruco's unit tests (a unique module name: other packages have a conftest too)."""
import cv2
import numpy as np


def project(T_cam_obj, pts_obj, K, D, noise_px=0.0, seed=0):
    """Pixels (N, 2) of points (N, 3) of a frame posed at T_cam_obj, plus Gaussian noise."""
    rvec, _ = cv2.Rodrigues(np.ascontiguousarray(T_cam_obj[:3, :3]))
    px, _ = cv2.projectPoints(np.asarray(pts_obj, dtype=float), rvec, T_cam_obj[:3, 3], K, D)
    px = px.reshape(-1, 2)
    if noise_px > 0.0:
        px = px + np.random.default_rng(seed).normal(0.0, noise_px, px.shape)
    return px
