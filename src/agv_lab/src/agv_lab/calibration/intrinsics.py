"""Camera intrinsics: a printable checkerboard, and K + plumb_bob D from its views (no ROS).

The lab's path is ROS's ``camera_calibration`` (cameracalibrator.py, the same OpenCV calls);
``ost_camera`` turns its ost.yaml into robot.yaml's camera keys. ``calibrate`` runs the
calibration itself on images (from a bag, or the simulator's renders in the tests):
``cv2.findChessboardCorners`` + ``cornerSubPix`` + ``cv2.calibrateCamera`` with k3 fixed at 0
as camera_calibration does by default (two radial coefficients: a mild lens, ``fix_k3``).
"""
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    distortion: tuple            # plumb_bob k1 k2 p1 p2 k3
    rms_px: float                # reprojection RMS of the calibration
    views: int

    def matrix(self):
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]])


def parse_pattern(text):
    """'8x6' -> (8, 6): inner corners per row and per column."""
    try:
        cols, rows = (int(v) for v in text.lower().split("x"))
    except ValueError as err:
        raise ValueError("pattern must be COLSxROWS of inner corners, e.g. 8x6, got %r" % text) from err
    if cols < 3 or rows < 3:
        raise ValueError("a checkerboard needs at least 3x3 inner corners")
    return cols, rows


def checkerboard_image(pattern, px_per_square=40, margin_squares=1):
    """Square uint8 bitmap of a checkerboard with ``pattern`` inner corners and a white margin;
    returns (image, side in squares). The board is centred; the top-left square is black."""
    cols, rows = pattern
    n = max(cols, rows) + 1 + 2 * margin_squares
    image = np.full((n * px_per_square, n * px_per_square), 255, dtype=np.uint8)
    x0 = (n - (cols + 1)) * px_per_square // 2
    y0 = (n - (rows + 1)) * px_per_square // 2
    for j in range(rows + 1):
        for i in range(cols + 1):
            if (i + j) % 2 == 0:
                image[y0 + j * px_per_square:y0 + (j + 1) * px_per_square,
                      x0 + i * px_per_square:x0 + (i + 1) * px_per_square] = 0
    return image, n


def object_points(pattern, square_m):
    """Inner corners (cols*rows, 3) on the board plane, row by row (OpenCV's order)."""
    cols, rows = pattern
    grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2).astype(np.float32)
    return np.hstack([grid * square_m, np.zeros((len(grid), 1), dtype=np.float32)])


def find_corners(gray, pattern):
    """Sub-pixel inner corners (N, 1, 2) float32, or None when the board is not fully seen."""
    found, corners = cv2.findChessboardCorners(gray, pattern, flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                               | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not found:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    return cv2.cornerSubPix(gray, corners, (5, 5), (-1, -1), criteria)


def calibrate(images, pattern, square_m, fix_k3=True, min_views=8):
    """Intrinsics from gray images of the checkerboard (those without the full board are skipped)."""
    found = [c for c in (find_corners(img, pattern) for img in images) if c is not None]
    if len(found) < min_views:
        raise ValueError("the board was found in %d images, %d needed" % (len(found), min_views))
    h, w = images[0].shape[:2]
    obj = object_points(pattern, square_m)
    flags = cv2.CALIB_FIX_K3 if fix_k3 else 0
    rms, K, D, _, _ = cv2.calibrateCamera([obj] * len(found), found, (w, h), None, None, flags=flags)
    D = np.ravel(D)
    return Intrinsics(float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]),
                      tuple(float(v) for v in D[:5]), float(rms), len(found))


def ost_camera(ost):
    """robot.yaml camera keys from camera_calibration's ost.yaml dict (camera_matrix, distortion_coefficients)."""
    K = np.asarray(ost["camera_matrix"]["data"], dtype=float).reshape(3, 3)
    D = [float(v) for v in ost["distortion_coefficients"]["data"]]
    return {"width_px": int(ost["image_width"]), "height_px": int(ost["image_height"]), "fx_px": float(K[0, 0]),
            "fy_px": float(K[1, 1]), "cx_px": float(K[0, 2]), "cy_px": float(K[1, 2]), "distortion": D}


def max_distortion_difference_px(K_a, D_a, K_b, D_b, size, step_px=20):
    """Largest distance (px) between where two camera models put the same rays, over the image:
    the pixels are undistorted with model a and projected again with model b."""
    w, h = size
    u, v = np.meshgrid(np.arange(0, w + 1, step_px, dtype=float), np.arange(0, h + 1, step_px, dtype=float))
    px = np.column_stack([u.ravel(), v.ravel()]).reshape(-1, 1, 2)
    rays = cv2.undistortPoints(px, K_a, np.asarray(D_a, dtype=float))
    rays3 = np.hstack([rays.reshape(-1, 2), np.ones((rays.shape[0], 1))])
    back, _ = cv2.projectPoints(rays3, np.zeros(3), np.zeros(3), K_b, np.asarray(D_b, dtype=float))
    return float(np.max(np.linalg.norm(back.reshape(-1, 2) - px.reshape(-1, 2), axis=1)))
