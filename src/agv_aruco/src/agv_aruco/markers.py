"""Per-marker geometry (SPEC Sec. 3, paper Sec. 4.1, Eqs. 3-13 and the region table of Eq. 18).

Camera frame: OpenCV's optical frame (z forward, x right, y down). Marker frame: x right along
the face, y up, z out of the face towards the camera (agv_common.device). A marker pose is the
marker frame in the camera frame: ``p_cam = R @ p_marker + t``.
"""
import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from agv_common.angles import wrap_angle
from agv_common.device import marker_corners_local


@dataclass
class MarkerPose:
    """One detected marker with its IPPE pose (the better of the two solutions).

    ``corners_px`` (4, 2) TL, TR, BR, BL; ``R`` (3, 3) and ``t`` (3,) [m] marker in camera;
    ``reprojection_error_px`` RMS of the chosen solution, ``second_error_px`` of the other one
    (the chosen one is the lower-error one unless the upright prior resolved an ambiguity).
    """
    marker_id: int
    corners_px: np.ndarray
    area_px: float
    R: np.ndarray
    t: np.ndarray
    reprojection_error_px: float
    second_error_px: float
    ambiguous: bool
    R_second: object = None     # rotation of the other IPPE solution (None if there was one only)
    t_second: object = None


def shoelace_area(corners_px):
    """Eq. 13: A = 1/2 |sum_k (x_k y_(k+1) - x_(k+1) y_k)| of a polygon (N, 2) [px] -> px^2."""
    pts = np.asarray(corners_px, dtype=float).reshape(-1, 2)
    if len(pts) == 4:    # the same sum regrouped: (p2 - p0) x (p3 - p1), on Python floats (every marker)
        (x0, y0), (x1, y1), (x2, y2), (x3, y3) = pts.tolist()
        return 0.5 * abs((x2 - x0) * (y3 - y1) - (x3 - x1) * (y2 - y0))
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * abs(float(x[:-1] @ y[1:] - x[1:] @ y[:-1] + x[-1] * y[0] - x[0] * y[-1]))


def shoelace_areas(corners_px):
    """Eq. 13 for many polygons (M, N, 2) [px] at once -> (M,) px^2."""
    pts = np.asarray(corners_px, dtype=float)
    nxt = pts[:, list(range(1, pts.shape[1])) + [0]]
    return 0.5 * np.abs((pts[..., 0] * nxt[..., 1] - nxt[..., 0] * pts[..., 1]).sum(axis=1))


def rodrigues(rvec):
    """Eqs. 3-6: theta = |r|, k = r/theta, R = I + sin(theta)[k]x + (1 - cos(theta))[k]x^2."""
    r = np.asarray(rvec, dtype=float).reshape(3)
    theta = float(np.linalg.norm(r))
    if theta < 1e-12:
        return np.eye(3)
    k = r / theta
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * (K @ K)


def solve_pnp_all(obj, img, K, D, flags):
    """(R, t, rms px) of every solution cv2.solvePnPGeneric returns with ``flags``."""
    if not (all_finite(img) and all_finite(obj)):
        return []
    try:
        count, rvecs, tvecs, errors = cv2.solvePnPGeneric(obj, img, K, D, flags=flags)
    except cv2.error:          # degenerate points (e.g. collinear corners): no solution
        return []
    errors = np.asarray(errors, dtype=float).reshape(-1).tolist()   # cv2.Rodrigues = Eqs. 3-6 (rodrigues(), tested)
    return [(cv2.Rodrigues(rvecs[i])[0], np.asarray(tvecs[i], dtype=float).reshape(3), errors[i])
            for i in range(count) if finite_solution(rvecs[i], tvecs[i], errors[i])]


def all_finite(values):
    """True when an array has no NaN/inf (its sum is finite; only sums beyond 1e308 would also say
    False). One C reduction: np.all(np.isfinite(x)) costs three numpy calls, on every marker."""
    return math.isfinite(float(np.asarray(values, dtype=float).sum()))


def finite_solution(rvec, tvec, error):
    """A solvePnP solution without NaN/inf (they come out of degenerate corners)."""
    return math.isfinite(sum(np.asarray(rvec, dtype=float).ravel().tolist())
                         + sum(np.asarray(tvec, dtype=float).ravel().tolist()) + float(error))


@functools.lru_cache(maxsize=16)
def _square_corners(marker_size_m):
    """agv_common.device.marker_corners_local as float64 (4, 3), read-only, cached per size."""
    obj = marker_corners_local(marker_size_m).astype(np.float64)
    obj.setflags(write=False)
    return obj


def ippe_solutions(corners_px, marker_size_m, K, D, sqpnp_above_rms_px=0.0):
    """Both IPPE_SQUARE solutions for one marker: list of (R, t, rms_error_px), best first.

    OpenCV 4.10's IPPE is not exact on some oblique views (0.1 px median, up to 3 px on noise-free
    corners of very oblique close markers, which Levenberg-Marquardt does not repair), so SQPnP's
    global optimum replaces the IPPE branch with the nearer face normal when it fits better; the
    other branch stays as the alternative. SQPnP is run only when IPPE's best RMS exceeds
    ``sqpnp_above_rms_px`` (it costs twice IPPE; 0 = always).
    """
    obj = _square_corners(float(marker_size_m))
    img = np.asarray(corners_px, dtype=np.float64).reshape(4, 1, 2)
    solutions = solve_pnp_all(obj, img, K, D, cv2.SOLVEPNP_IPPE_SQUARE)
    if solutions and min(s[2] for s in solutions) <= sqpnp_above_rms_px:
        solutions.sort(key=lambda s: s[2])
        return solutions
    sqpnp = solve_pnp_all(obj, img, K, D, cv2.SOLVEPNP_SQPNP)
    if solutions and sqpnp:
        R, t, err = sqpnp[0]
        normal = R[:, 2]
        i = max(range(len(solutions)), key=lambda k: float(normal @ solutions[k][0][:, 2]))
        if err < solutions[i][2]:
            solutions[i] = (R, t, err)
    solutions.sort(key=lambda s: s[2])
    return solutions


def marker_pose(marker_id, corners_px, marker_size_m, K, D, ambiguity_ratio, up_camera=None, sqpnp_above_rms_px=0.0):
    """SPEC Sec. 3: the IPPE solution with the lower reprojection error, flagged ``ambiguous`` when
    best_error / second_error > ``ambiguity_ratio`` (the two explain the corners about equally well).

    Every marker is mounted upright (SPEC Sec. 2), so when ``up_camera`` (the world's up in the
    camera frame) is given, an ambiguous pair is resolved in favour of the solution whose face
    normal is closer to horizontal. Returns None when solvePnP gives no solution.
    """
    solutions = ippe_solutions(corners_px, marker_size_m, K, D, sqpnp_above_rms_px)
    if not solutions:
        return None
    best, second = solutions[0][2], (solutions[1][2] if len(solutions) > 1 else float("inf"))
    ambiguous = second <= 0.0 or (math.isfinite(second) and best / second > ambiguity_ratio)
    if ambiguous and up_camera is not None and len(solutions) > 1:
        tilt = [abs(float(np.dot(R[:, 2], up_camera))) for R, _, _ in solutions[:2]]
        if tilt[1] < tilt[0]:
            solutions = [solutions[1], solutions[0]] + solutions[2:]
    R, t, err = solutions[0]
    R2, t2, err2 = solutions[1] if len(solutions) > 1 else (None, None, float("inf"))
    corners = np.asarray(corners_px, dtype=float).reshape(4, 2)
    return MarkerPose(int(marker_id), corners, shoelace_area(corners), R, t, err, err2, bool(ambiguous), R2, t2)


def device_centre(R, t, apothem_m):
    """Eqs. 10-12, exact form: c = t - d R[:, 2], the device axis point behind the face (camera frame, m).

    ``apothem_m`` is d_z: 4.808 cm for a hexagon face, 1.5 cm for a cube face (paper).
    """
    return np.asarray(t, dtype=float).reshape(3) - apothem_m * np.asarray(R, dtype=float)[:, 2]


def face_pitch(R):
    """Eq. 7: the face's rotation about the camera's vertical axis, rad.

    The paper reads it from the transposed rotation; with the face normal n = R[:, 2] it is
    pitch = atan2(n_x, -n_z): 0 when the face looks straight at the camera, positive when the face
    normal turns towards the image's right (+x of the camera).
    """
    n = np.asarray(R, dtype=float)[:, 2]
    return math.atan2(n[0], -n[2])


def rot_y(angle_rad):
    """Rotation (3x3) about the camera's y axis."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def device_centre_paper(t, pitch_rad, apothem_m):
    """Eqs. 8-11, the paper's form: rotate virtually by the pitch so that the face is parallel to
    the image plane, then add d = [0, 0, d_z] along the rotated axis: c = t + R_y(-pitch) d.

    Equal to ``device_centre`` when the face normal is horizontal in the camera (upright face,
    level camera), which the paper assumes.
    """
    return np.asarray(t, dtype=float).reshape(3) + rot_y(-pitch_rad) @ np.array([0.0, 0.0, apothem_m])


# Eq. 18 region table (paper): offset theta_o by the face index seen. Face 1 looks backwards, so
# an observer behind the device sees it: theta_o = 0. Faces follow CCW (SPEC Sec. 2), so face k
# seen means the device is turned by -(k - 1) * 60 deg. Face 4 (the front) is +pi or -pi.
REGION_OFFSET_DEG = {1: 0.0, 2: -60.0, 3: -120.0, 4: None, 5: 120.0, 6: 60.0,
                     7: 0.0, 8: -90.0, 9: None, 10: 90.0}


def region_offset(face_index, pitch_rad):
    """theta_o of Eq. 18 for face ``face_index`` (1..6 hexagon, 7..10 cube), rad.

    The face opposite face 1 (4, or 9 on the cube) gives -pi when the pitch is positive and +pi
    otherwise, so that pitch + theta_o stays in (-pi, pi] (paper).
    """
    if face_index not in REGION_OFFSET_DEG:
        raise ValueError("face index must be 1..10, got %r" % face_index)
    offset = REGION_OFFSET_DEG[face_index]
    if offset is None:
        return -math.pi if pitch_rad > 0.0 else math.pi
    return math.radians(offset)


def heading_paper(pitch_rad, face_index, theta_p_rad):
    """Eq. 18: heading of the observed part in the observer's base_link = pitch + theta_o + theta_p."""
    return wrap_angle(pitch_rad + region_offset(face_index, pitch_rad) + theta_p_rad)


def heading_closed_form(R, normal_yaw_rad, theta_p_rad):
    """Eq. 18, closed form: wrap(psi_n - alpha_k) + theta_p with psi_n = atan2(-n_x, n_z), n = R[:, 2].

    psi_n is the face normal's heading in the camera's horizontal plane (forward = z, left = -x),
    alpha_k (``normal_yaw_rad``) the face's outward-normal heading in its part's frame.
    """
    n = np.asarray(R, dtype=float)[:, 2]
    return wrap_angle(math.atan2(-n[0], n[2]) - normal_yaw_rad + theta_p_rad)


def heading_in_base(R, normal_yaw_rad, R_base_camera):
    """Eq. 18 on the exact camera chain: heading = wrap(atan2(n_y, n_x) - alpha_k) of the face normal
    n = R_base_camera R[:, 2] in the observer's base_link.

    ``R_base_camera`` is the rotation of T_base_camera(theta_p) (agv_common.device): the platform
    angle with the servo's calibrated zero and the camera's calibrated mount rotation in it. For the
    designed camera (level, turned by theta_p alone) it equals ``heading_closed_form``; a calibrated
    mount yaw or servo zero of delta turns the heading by delta, which the closed form leaves out.
    """
    n = np.asarray(R_base_camera, dtype=float) @ np.asarray(R, dtype=float)[:, 2]
    return wrap_angle(math.atan2(n[1], n[0]) - normal_yaw_rad)
