"""Small nonlinear least squares for the calibration tools: Gauss-Newton with a forward-difference
Jacobian (a handful of parameters, a few thousand residuals), and the shared reprojection residual."""
import math

import cv2
import numpy as np


def gauss_newton(residual, p0, step=1e-6, iterations=30, tolerance=1e-9):
    """(p, rms, std): ``residual(p)`` -> (N,) minimised from ``p0``; ``std`` the 1-sigma of p from
    the final residuals' variance and the Jacobian (independent, equal-variance residuals)."""
    p = np.asarray(p0, dtype=float).copy()
    n = len(p)

    def jacobian(r0):
        return np.column_stack([(residual(p + np.eye(n)[i] * step) - r0) / step for i in range(n)])

    for _ in range(iterations):
        r = residual(p)
        dp = np.linalg.lstsq(jacobian(r), -r, rcond=None)[0]
        p = p + dp
        if np.max(np.abs(dp)) < tolerance:
            break
    r = residual(p)
    J = jacobian(r)
    sigma2 = float(r @ r) / max(len(r) - n, 1)
    try:
        std = np.sqrt(np.diag(sigma2 * np.linalg.inv(J.T @ J)))
    except np.linalg.LinAlgError:
        std = np.full(n, math.inf)
    return p, math.sqrt(float(r @ r) / max(len(r), 1)), tuple(float(v) for v in std)


def reprojection(T_cam_obj, obj, img, K, D):
    """Pixel residuals (2N,) of object points ``obj`` (N, 3) seen at ``img`` (N, 2) from T_cam_obj."""
    rvec, _ = cv2.Rodrigues(T_cam_obj[:3, :3])
    px, _ = cv2.projectPoints(np.asarray(obj, dtype=float), rvec, T_cam_obj[:3, 3], K, D)
    return (px.reshape(-1, 2) - img).ravel()
