"""Global pose of the observing robot from a ChArUco diamond (SPEC Sec. 6, Eqs. 19-23, 45).

The diamond frame (agv_common.device.T_map_landmark): origin at its centre, x right, y up, z out of
the face into the arena. The chain: T_map_camera = T_map_landmark inv(T_camera_landmark),
T_map_base = T_map_camera inv(T_base_camera(theta_p)).
"""
import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from agv_common.angles import wrap_angle
from agv_common.device import T_map_landmark, diamond_inner_corners_local
from agv_common.transforms import inv_T, make_T, pose2d_from_T

from agv_aruco.covariance import add_platform_angle_term, landmark_covariance
from agv_aruco.markers import face_pitch, shoelace_area, solve_pnp_all
from agv_aruco.planar import MAP_POINTS, base_camera, camera_base, fit_planar


@dataclass
class LandmarkEstimate:
    """The observer's base_link in map from one diamond: ``robot_pose`` (x, y, theta) [m, m, rad]."""
    landmark_id: int
    robot_pose: tuple
    covariance: np.ndarray
    distance_m: float
    reprojection_error_px: float
    T_camera_landmark: np.ndarray
    corners_px: np.ndarray


AMBIGUOUS = "ambiguous"     # estimate_landmark's answer for a diamond whose two pose branches both fit


@functools.lru_cache(maxsize=64)
def diamond_marker_corners_local(landmark_set, marker_ids):
    """Corners (4, 4, 3) of the diamond's 4 markers in the diamond frame, in ``marker_ids`` order
    (cached per landmark: the result is read-only).

    OpenCV's CharucoBoard places them with the origin at the board's top-left and y down; the
    diamond frame has its origin at the centre and y up.
    """
    board = cv2.aruco.CharucoBoard((3, 3), landmark_set.square_length_m, landmark_set.marker_length_m,
                                   cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                   np.arange(4, dtype=np.int32))
    half = 1.5 * landmark_set.square_length_m
    pts = np.asarray(board.getObjPoints(), dtype=float).reshape(4, 4, 3)
    local = np.zeros_like(pts)
    local[:, :, 0] = pts[:, :, 0] - half
    local[:, :, 1] = half - pts[:, :, 1]
    local.setflags(write=False)
    return local


@functools.lru_cache(maxsize=256)
def diamond_points_local(landmark_set, marker_ids, seen):
    """The diamond's 4 inner corners, then the corners of its markers number ``seen`` (indices into
    ``marker_ids``), in the diamond frame ((4 + 4 len(seen)), 3), read-only, cached."""
    local = diamond_marker_corners_local(landmark_set, marker_ids)
    pts = np.vstack([diamond_inner_corners_local(landmark_set)] + [local[i] for i in seen])
    pts.setflags(write=False)
    return pts


@functools.lru_cache(maxsize=64)
def landmark_pose_in_map(landmark):
    """T_map_landmark of a scenario landmark (agv_common.device), cached: read-only."""
    T = T_map_landmark(landmark)
    T.setflags(write=False)
    return T


def planar_pose_solutions(obj_pts, img_pts, K, D, fallback_rms_px):
    """Candidate poses of planar points (z = 0 in the target frame), lowest RMS first: both IPPE
    solutions, plus SQPnP's global optimum when IPPE's best RMS exceeds ``fallback_rms_px`` (IPPE
    can fail on an exactly fronto-parallel view of many points). List of (T_camera_target, rms px)."""
    obj = np.asarray(obj_pts, dtype=np.float64)
    img = np.asarray(img_pts, dtype=np.float64).reshape(-1, 1, 2)
    out = _solutions(obj, img, K, D, cv2.SOLVEPNP_IPPE_SQUARE if len(obj) == 4 else cv2.SOLVEPNP_IPPE)
    if len(obj) > 4 and (not out or min(rms for _, rms in out) > fallback_rms_px):
        out += _solutions(obj, img, K, D, cv2.SOLVEPNP_SQPNP)
    return sorted(out, key=lambda s: s[1])


def _solutions(obj, img, K, D, flags):
    """(T, rms px) of every finite solution, from markers.solve_pnp_all."""
    return [(make_T(R, t), rms) for R, t, rms in solve_pnp_all(obj, img, K, D, flags)]


def distinct_solutions(solutions, min_angle_rad):
    """Drop solutions whose rotation is within ``min_angle_rad`` of a better one (SQPnP often
    repeats an IPPE branch). ``solutions`` sorted best first; the order is kept."""
    kept = []
    for T, rms in solutions:
        if all(rotation_angle(T[:3, :3], T_kept[:3, :3]) > min_angle_rad for T_kept, _ in kept):
            kept.append((T, rms))
    return kept


def rotation_angle(R_a, R_b):
    """Angle of the rotation R_a' R_b, rad: acos((trace(R_a' R_b) - 1) / 2), trace(R_a' R_b) = sum(R_a * R_b)."""
    return math.acos(min(max((float((R_a * R_b).sum()) - 1.0) / 2.0, -1.0), 1.0))


def upright_tilt(T_camera_landmark, theta_p_rad, hardware):
    """|vertical component| of the diamond's normal seen through the level camera (0 = upright)."""
    n_base = base_camera(theta_p_rad, hardware)[:3, :3] @ T_camera_landmark[:3, 2]
    return abs(float(n_base[2]))


def robot_pose_from_landmark(T_camera_landmark, landmark, theta_p_rad, hardware):
    """Eqs. 19-23, exact chain: T_map_base = T_map_lm inv(T_cam_lm) inv(T_base_cam(theta_p)) -> (x, y, theta)."""
    T_map_camera = landmark_pose_in_map(landmark) @ inv_T(T_camera_landmark)
    return pose2d_from_T(T_map_camera @ camera_base(theta_p_rad, hardware))


def heading_eq45(T_camera_landmark, landmark, theta_p_rad):
    """Eq. 45 (paper): robot heading = camera heading - theta_p + a constant offset per wall.

    The camera heading seen from the diamond is -pitch (Eq. 7 pitch of the diamond's face), and the
    offset is normal_yaw - pi (+pi/2 for the +y wall, for a robot driving along +x with the camera
    turned left as for one driving along -x with it turned right).
    """
    return wrap_angle(-face_pitch(T_camera_landmark[:3, :3]) - theta_p_rad + wall_offset(landmark))


def wall_offset(landmark):
    """The constant of Eq. 45 for a landmark's wall: its normal heading minus pi, rad."""
    return wrap_angle(landmark.normal_yaw - math.pi)


def refine_planar(pose, obj_local, img_pts, landmark, theta_p_rad, hardware, K, D, iterations, tolerance):
    """Beyond the paper: fit (x, y, theta) of base_link in map with the camera's height and tilt fixed
    by the mount (the robot stands on the floor), from the 6-DOF chain's pose. Returns (pose, rms px)."""
    T = landmark_pose_in_map(landmark)
    obj_map = obj_local @ T[:3, :3].T + T[:3, 3]
    return fit_planar(MAP_POINTS, obj_map, base_camera(theta_p_rad, hardware), img_pts, K, D, pose, iterations,
                      tolerance)


def choose_candidate(candidates, ambiguity_ratio, theta_p_rad, hardware, planar=False):
    """The (T_cam_lm, pose, rms) with the lowest RMS; when the two are ambiguous (best / second >
    ``ambiguity_ratio``) and the poses are 6-DOF ones, the one whose diamond stands upright, as every
    landmark hangs on a wall. ``planar``: the poses are planar fits, whose RMS already includes that
    constraint (the 6-DOF tilts are both ~0 then and picked the mirrored branch on far oblique
    diamonds: 100 deg wrong), so the lowest RMS wins."""
    ranked = sorted(candidates, key=lambda c: c[2])
    if planar or len(ranked) < 2 or ranked[1][2] <= 0.0 or ranked[0][2] / ranked[1][2] <= ambiguity_ratio:
        return ranked[0]
    return min(ranked[:2], key=lambda c: upright_tilt(c[0], theta_p_rad, hardware))


def estimate_landmark(landmark, landmark_set, inner_px, marker_px, theta_p_rad, hardware, K, D, params,
                      theta_p_sigma_rad=0.0):
    """One diamond -> LandmarkEstimate, None when its pose cannot be solved, or ``AMBIGUOUS`` when two
    pose branches fit about equally well with headings more than ``max_ambiguous_heading_gap_rad`` apart.

    ``inner_px`` (4, 2) the inner corners TL, TR, BR, BL; ``marker_px`` dict marker id -> (4, 2)
    corners of the diamond's markers (used when ``landmark.use_marker_corners``). ``theta_p_sigma_rad``:
    how uncertain ``theta_p_rad`` is (the platform turning while the image was taken), propagated
    into the covariance through d pose / d theta_p.
    """
    seen = [i for i, m in enumerate(landmark.marker_ids) if m in marker_px and params.landmark.use_marker_corners]
    obj = diamond_points_local(landmark_set, landmark.marker_ids, tuple(seen))
    img = np.vstack([np.asarray(inner_px, dtype=float).reshape(4, 2)]
                    + [np.asarray(marker_px[landmark.marker_ids[i]], dtype=float).reshape(4, 2) for i in seen])
    solutions = planar_pose_solutions(obj, img, K, D, params.max_reprojection_error_px)
    if not solutions:
        return None
    solutions = distinct_solutions(solutions, params.landmark.duplicate_solution_rad)
    if len(solutions) > 1 and solutions[0][1] / max(solutions[1][1], 1e-12) <= params.ambiguity_ratio:
        solutions = solutions[:1]           # clear winner: no need to refine the other branch
    candidates = []
    for T_cam_lm, rms in solutions[:2]:
        pose = robot_pose_from_landmark(T_cam_lm, landmark, theta_p_rad, hardware)
        if params.landmark.planar_refine:
            pose, rms = refine_planar(pose, obj, img, landmark, theta_p_rad, hardware, K, D,
                                      params.planar_fit_iterations, params.planar_fit_tolerance)
        candidates.append((T_cam_lm, pose, rms))
    best = choose_candidate(candidates, params.ambiguity_ratio, theta_p_rad, hardware, params.landmark.planar_refine)
    gap = heading_gap(candidates, best, params.ambiguity_ratio)
    if gap > params.landmark.max_ambiguous_heading_gap_rad:
        return AMBIGUOUS
    T_cam_lm, pose, rms = best
    t = T_cam_lm[:3, 3]
    distance = math.sqrt(float(t @ t))
    cam_x, cam_y = camera_xy_in_map(pose, base_camera(theta_p_rad, hardware))
    ray = math.atan2(landmark.y - cam_y, landmark.x - cam_x)
    view_angle = wrap_angle(ray + math.pi - landmark.normal_yaw)     # 0: the camera sees the diamond head-on
    area = 9.0 * shoelace_area(inner_px)   # the whole 3x3 diamond
    cov = landmark_covariance(params.covariance.landmark, params.covariance, distance, ray, area, rms, view_angle,
                              1.5 * landmark_set.square_length_m, (pose[0] - landmark.x, pose[1] - landmark.y), gap)
    if theta_p_sigma_rad > 0.0:
        cov = add_platform_angle_term(cov, platform_angle_jacobian(T_cam_lm, landmark, theta_p_rad, hardware),
                                      theta_p_sigma_rad, params.covariance)
    return LandmarkEstimate(landmark.id, pose, cov, distance, rms, T_cam_lm, img[:4])


def platform_angle_jacobian(T_camera_landmark, landmark, theta_p_rad, hardware, step_rad=1e-4):
    """d (x, y, theta) of base_link in map / d theta_p through the exact chain (Eqs. 19-23), central
    difference: the camera stays where the image puts it, so a platform angle error turns the base
    about the platform axis (theta by -1 per rad, the position by the lever base - axis)."""
    a = robot_pose_from_landmark(T_camera_landmark, landmark, theta_p_rad + step_rad, hardware)
    b = robot_pose_from_landmark(T_camera_landmark, landmark, theta_p_rad - step_rad, hardware)
    return np.array([a[0] - b[0], a[1] - b[1], float(wrap_angle(a[2] - b[2]))]) / (2.0 * step_rad)


def camera_xy_in_map(pose, T_base_camera):
    """(x, y) of the camera in map for base_link at ``pose`` (x, y, theta): pose (+) T_base_camera's xy."""
    c, si = math.cos(pose[2]), math.sin(pose[2])
    tx, ty = float(T_base_camera[0, 3]), float(T_base_camera[1, 3])
    return pose[0] + c * tx - si * ty, pose[1] + si * tx + c * ty


def heading_gap(candidates, best, ambiguity_ratio):
    """|heading difference| to the other candidate when it fits about as well as ``best`` (RMS ratio
    above ``ambiguity_ratio``), else 0: the heading is then as likely to be the other one, rad."""
    others = [c for c in candidates if c is not best]
    if not others:
        return 0.0
    other = min(others, key=lambda c: c[2])
    if not (best[2] > 0.0 and other[2] > 0.0 and min(best[2], other[2]) / max(best[2], other[2]) > ambiguity_ratio):
        return 0.0
    return abs(float(wrap_angle(other[1][2] - best[1][2])))

