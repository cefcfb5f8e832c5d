"""Relative pose of another robot's device (SPEC Secs. 4-5, paper Secs. 4.2-4.3, Eqs. 14-18).

Two methods, selected by the ``method`` parameter:
- ``paper``: each marker gives a device centre (Eq. 11); the centres are averaged with their
  pixel areas as weights (Eqs. 14-16); the heading comes from the largest hexagon face (Eq. 18).
- ``rigid`` (beyond the paper): one solvePnP over all corners of the visible faces of one part
  against the device's 3D model (agv_common.device faces), started from the best marker's pose.
"""
import dataclasses
import math
from dataclasses import dataclass, field
from typing import List, Optional

import cv2
import numpy as np

from agv_common.angles import angle_diff, wrap_angle
from agv_common.device import HEXAGON, marker_corners_local
from agv_common.transforms import T_from_pose2d, inv_T, make_T, pose2d_from_T, yaw_of

from agv_aruco.covariance import planar_covariance
from agv_aruco.markers import device_centre, face_pitch, heading_in_base
from agv_aruco.planar import OBJECT_POINTS, base_camera, fit_planar, planar_information


@dataclass
class FaceObservation:
    """A detected marker matched to its face, with the device centre it implies (Eq. 11)."""
    pose: object            # markers.MarkerPose
    face: object            # agv_common.device.Face
    centre_camera: np.ndarray
    pitch: float


@dataclass
class DeviceEstimate:
    """One observed device. ``relative`` (x, y, theta) [m, m, rad] is the observed robot's base_link
    in the observer's base_link; ``covariance`` (3, 3) of it; ``global_pose`` in map or None."""
    robot_id: int
    method: str
    centre_camera: np.ndarray
    bearing: float
    relative: tuple
    heading_valid: bool
    covariance: np.ndarray
    distance_m: float
    area_px: float
    reprojection_error_px: float
    faces: List[FaceObservation] = field(default_factory=list)
    global_pose: Optional[tuple] = None


def nominal_face_pose(pose, face):
    """The marker's pose turned into its nominal face's pose: T_cam_marker inv(T_face_marker) for
    both IPPE branches, when the marker's placement was calibrated (``face.T_face_marker``,
    robot.yaml's ``device.marker_offsets``); ``pose`` itself when it sits as designed. The paper's
    Eqs. 10-18 assume the marker on its nominal face (apothem, alpha_k)."""
    if face.T_face_marker is None:
        return pose
    T_marker_face = inv_T(face.T_face_marker)

    def corrected(R, t):
        if R is None:
            return None, None
        T = make_T(R, np.asarray(t, dtype=float).reshape(3)) @ T_marker_face
        return T[:3, :3], T[:3, 3]

    (R, t), (R2, t2) = corrected(pose.R, pose.t), corrected(pose.R_second, pose.t_second)
    return dataclasses.replace(pose, R=R, t=t, R_second=R2, t_second=t2)


def nominal_T_part_face(face):
    """The nominal face frame in its part (FaceObservation poses are the nominal face's)."""
    return face.T_part_face if face.T_face_marker is None else face.T_part_face @ inv_T(face.T_face_marker)


def observe_face(pose, face):
    """Eqs. 7-12 for one marker: its pitch and the device centre behind it (camera frame, m), from
    the nominal face's pose (``nominal_face_pose``: calibrated marker placement applied)."""
    pose = nominal_face_pose(pose, face)
    return FaceObservation(pose, face, device_centre(pose.R, pose.t, face.apothem_m), face_pitch(pose.R))


def area_weighted_centre(centres, areas):
    """Eqs. 14-16: A = sum A_i, c_bar = (1/A) sum A_i c_i; centres (N, 3) m, areas (N,) px^2."""
    centres = np.asarray(centres, dtype=float).reshape(-1, 3)
    areas = np.asarray(areas, dtype=float).reshape(-1)
    return (areas @ centres) / areas.sum()


def bearing_of(centre_camera):
    """atan2(x, z) of a point in the camera frame, rad (the platform PID's input, SPEC Sec. 8)."""
    return math.atan2(float(centre_camera[0]), float(centre_camera[2]))


def relative_position(centre_camera, theta_p_rad, hardware):
    """Eq. 17, exact: the centre in the observer's base_link, T_base_camera(theta_p) @ c -> (x, y) m."""
    T = base_camera(theta_p_rad, hardware)
    p = T[:2, :3] @ np.asarray(centre_camera, dtype=float).reshape(3) + T[:2, 3]
    return float(p[0]), float(p[1])


def relative_position_paper(centre_camera, theta_p_rad, hardware):
    """Eq. 17, the paper's form: in the platform frame p = [z_bar, -x_bar] + mount offset, then rotate
    by theta_p and add the platform axis. Equal to ``relative_position`` (the camera is level)."""
    mx, my, _ = hardware.camera.mount_xyz_m
    px, py = float(centre_camera[2]) + mx, -float(centre_camera[0]) + my
    c, s = math.cos(theta_p_rad), math.sin(theta_p_rad)
    ax, ay = hardware.axis_xy_m
    return ax + c * px - s * py, ay + s * px + c * py


def heading_face(faces, ambiguous_heading):
    """The largest-area hexagon face (Eq. 18); unambiguous ones first unless ``ambiguous_heading``."""
    hexagon = [f for f in faces if f.face.part == HEXAGON]
    if not ambiguous_heading and any(not f.pose.ambiguous for f in hexagon):
        hexagon = [f for f in hexagon if not f.pose.ambiguous]
    return max(hexagon, key=lambda f: f.pose.area_px) if hexagon else None


def body_from_centre(centre_xy, heading_rad, hardware):
    """The observed robot's base_link origin from its device axis point: axis - R(heading) axis_xy."""
    ax, ay = hardware.axis_xy_m
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return centre_xy[0] - (c * ax - s * ay), centre_xy[1] - (s * ax + c * ay)


def _estimate(robot_id, method, centre_camera, heading, faces, theta_p_rad, hardware, params, reproj_px):
    """Common tail of both methods: relative pose, bearing and covariance."""
    xy = relative_position(centre_camera, theta_p_rad, hardware)
    heading_valid = heading is not None
    if heading_valid:
        xy = body_from_centre(xy, heading, hardware)
    area = float(sum(f.pose.area_px for f in faces))
    centre_camera = np.asarray(centre_camera, dtype=float)
    distance = math.sqrt(float(centre_camera @ centre_camera))
    ray = wrap_angle(theta_p_rad - bearing_of(centre_camera))
    model = params.covariance.device_rigid if method == "rigid" else params.covariance.device_paper
    cov = planar_covariance(model, params.covariance, distance, ray, area, reproj_px)
    if not heading_valid:
        cov[2, 2] = params.covariance.max_sigma_rad ** 2      # no hexagon face: heading unknown
    return DeviceEstimate(robot_id, method, centre_camera, bearing_of(centre_camera),
                          (xy[0], xy[1], heading if heading_valid else 0.0), heading_valid, cov, distance, area,
                          reproj_px, faces)


def estimate_paper(robot_id, faces, theta_p_rad, hardware, params):
    """SPEC Secs. 4-5 (paper): area-weighted centre (Eqs. 14-16), heading of the largest hexagon face
    (Eq. 18 on the exact camera chain, markers.heading_in_base: the closed form and the region table
    of markers.heading_paper for the designed camera, plus a calibrated mount yaw and servo zero,
    which turn the camera and so every heading it measures). When that face is
    ambiguous, or its other IPPE branch fits within ``ambiguous_below_px`` RMS, the heading
    variance is at least the squared gap to the other IPPE branch's heading."""
    centre = area_weighted_centre([f.centre_camera for f in faces], [f.pose.area_px for f in faces])
    best = heading_face(faces, params.ambiguous_heading)
    R_base_cam = base_camera(theta_p_rad, hardware)[:3, :3]
    heading = None if best is None else heading_in_base(best.pose.R, best.face.normal_yaw, R_base_cam)
    reproj = sum(f.pose.reprojection_error_px * f.pose.area_px for f in faces) / sum(f.pose.area_px for f in faces)
    est = _estimate(robot_id, "paper", centre, heading, faces, theta_p_rad, hardware, params, reproj)
    if best is not None and best.pose.R_second is not None and (
            best.pose.ambiguous or best.pose.second_error_px <= params.ambiguous_below_px):
        # the other IPPE branch explains the corners as well (or within ambiguous_below_px RMS, where the
        # error ratio compares two noise levels): its heading is as likely as ours
        other = heading_in_base(best.pose.R_second, best.face.normal_yaw, R_base_cam)
        est.covariance[2, 2] = max(est.covariance[2, 2], float(angle_diff(other, heading)) ** 2)
    return est


def _part_model(faces):
    """Object points (4N, 3) in the part's frame and image points (4N, 2) of the faces of one part."""
    obj, img = [], []
    for f in faces:
        local = np.column_stack([marker_corners_local(f.face.marker_size_m), np.ones(4)])
        obj.append((f.face.T_part_face @ local.T).T[:, :3])
        img.append(f.pose.corners_px)
    return np.vstack(obj), np.vstack(img)


def rigid_part_pose(faces, K, D):
    """One solvePnP (iterative, from the largest face's IPPE pose) over all corners of one part.

    Returns (T_camera_part 4x4, rms reprojection error px)."""
    best = max(faces, key=lambda f: f.pose.area_px)
    T0 = make_T(best.pose.R, best.pose.t) @ inv_T(nominal_T_part_face(best.face))
    obj, img = _part_model(faces)
    rvec0, _ = cv2.Rodrigues(T0[:3, :3])
    ok, rvec, tvec = cv2.solvePnP(obj, img.reshape(-1, 1, 2), K, D, rvec0.copy(), T0[:3, 3].copy().reshape(3, 1),
                                  useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        rvec, tvec = rvec0, T0[:3, 3].reshape(3, 1)
    proj, _ = cv2.projectPoints(obj, rvec, tvec, K, D)
    rms = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img) ** 2, axis=1))))
    R, _ = cv2.Rodrigues(rvec)
    return make_T(R, np.asarray(tvec, dtype=float).reshape(3)), rms


def planar_candidates(faces, T_cam_part, theta_p_rad, hardware, yaw_seeds=0):
    """Start poses (x, y, theta) of the observed base_link in the observer's base_link for the planar
    fit: the 6-DOF rigid pose, both IPPE branches of the largest hexagon face, and ``yaw_seeds``
    headings spread evenly over the circle at the 6-DOF pose's position (the body turns about its
    axis, so a heading seed keeps the position: far, one-face views have a mirrored minimum that
    none of the first three starts may lie in)."""
    T_base_cam = base_camera(theta_p_rad, hardware)
    first = pose2d_from_T(T_base_cam @ T_cam_part)
    starts = [first]
    best = max(faces, key=lambda f: f.pose.area_px)
    for R, t in ((best.pose.R, best.pose.t), (best.pose.R_second, best.pose.t_second)):
        if R is not None:
            starts.append(pose2d_from_T(T_base_cam @ make_T(R, t) @ inv_T(nominal_T_part_face(best.face))))
    step = 2.0 * math.pi / yaw_seeds if yaw_seeds > 0 else 0.0
    starts.extend((first[0], first[1], wrap_angle(first[2] + k * step)) for k in range(1, yaw_seeds))
    return starts


def faces_towards_camera(faces, pose, T_base_cam):
    """True when every face's outward normal points towards the camera with the observed base_link
    at ``pose`` (x, y, theta) in the observer's base_link (a fit that shows a face from behind
    explains mirrored corners, not the device)."""
    T_cam_body = inv_T(T_base_cam) @ T_from_pose2d(pose)
    for f in faces:
        T = T_cam_body @ f.face.T_part_face
        if float(T[:3, 2] @ T[:3, 3]) >= 0.0:
            return False
    return True


@dataclass
class PlanarFit:
    """The chosen planar fit of ``fit_rigid_planar`` and the best other local minimum."""
    T_cam_part: np.ndarray
    rms_px: float
    pose: tuple
    second_rms_px: float = float("inf")   # best minimum whose heading differs by > distinct_rad
    second_heading: Optional[float] = None
    second_pose: Optional[tuple] = None


DISTINCT_MINIMUM_RAD = math.radians(3.0)   # planar-fit minima closer in heading than this are one


def fit_rigid_planar(faces, T_cam_part, theta_p_rad, hardware, K, D, iterations, tolerance, yaw_seeds=0,
                     clear_ratio=0.6, distinct_rad=DISTINCT_MINIMUM_RAD):
    """Beyond the paper: fit only (x, y, theta) of the observed robot (on the floor: height, roll and
    pitch known) to all hexagon corners, from each start of ``planar_candidates``; only fits that show
    every face from its front count. The lowest RMS over all faces' corners of the fits from the 6-DOF
    and IPPE starts wins; a fit from a heading seed replaces it only when its RMS is below
    ``clear_ratio`` x the winner's (a clearly better minimum the first starts missed). On a far face
    seen nearly head-on the RMS barely depends on the heading, and taking the lowest of all minima
    then follows the corner noise: measured worse than the IPPE-started fit (README "Ambiguity").

    Returns a PlanarFit; its ``second_*`` is the best fit whose heading differs from the winner's by
    more than ``distinct_rad``: the other side of a pose ambiguity, for the heading variance."""
    obj, img = _part_model(faces)
    T_base_cam = base_camera(theta_p_rad, hardware)
    starts = planar_candidates(faces, T_cam_part, theta_p_rad, hardware, yaw_seeds)
    n_first = len(starts) - max(yaw_seeds - 1, 0)
    fits = [fit_planar(OBJECT_POINTS, obj, T_base_cam, img, K, D, start, iterations, tolerance) for start in starts]
    ok = [math.isfinite(f[1]) and faces_towards_camera(faces, f[0], T_base_cam) for f in fits]
    first = [f for f, good in zip(fits[:n_first], ok[:n_first]) if good] or fits[:n_first]
    pose, rms = min(first, key=lambda f: f[1])
    seeded = [f for f, good in zip(fits[n_first:], ok[n_first:]) if good]
    if seeded:
        best_seeded = min(seeded, key=lambda f: f[1])
        if best_seeded[1] < clear_ratio * rms:
            pose, rms = best_seeded
    fit = PlanarFit(inv_T(T_base_cam) @ T_from_pose2d(pose), rms, pose)
    others = [f for f, good in zip(fits, ok) if good and abs(angle_diff(f[0][2], pose[2])) > distinct_rad]
    if others:
        second = min(others, key=lambda f: f[1])
        fit.second_rms_px, fit.second_heading, fit.second_pose = second[1], second[0][2], second[0]
    return fit


def rigid_information_covariance(faces, fit, theta_p_rad, hardware, K, D, model, cov_params):
    """Covariance (3, 3) of the planar fit's (x, y, theta) from its Gauss-Newton information:
    (inflation x information_gain x sigma_px)^2 inv(J'J), sigma_px = max(RMS, information_floor_px).
    It knows what the corners constrain (one far face: depth and heading poorly; several faces: well),
    which the distance/area model of ``planar_covariance`` does not. None when J'J is singular."""
    obj, img = _part_model(faces)
    info = planar_information(OBJECT_POINTS, obj, base_camera(theta_p_rad, hardware), img, K, D, fit.pose)
    sigma = model.inflation * model.information_gain * max(fit.rms_px, model.information_floor_px)
    try:
        cov = sigma * sigma * np.linalg.inv(info)
    except np.linalg.LinAlgError:
        return None
    if not np.isfinite(cov).all():
        return None
    cov = 0.5 * (cov + cov.T)
    cov[:2, :2] += np.eye(2) * (model.inflation * model.position_floor_m) ** 2
    cov[2, 2] = min(cov[2, 2] + (model.inflation * model.heading_floor_rad) ** 2, cov_params.max_sigma_rad ** 2)
    return cov


def estimate_rigid(robot_id, faces, theta_p_rad, hardware, K, D, params):
    """Beyond the paper: the hexagon faces (if any, fixed to the observed body) or else the cube faces
    as one rigid board; centre = the part's axis point at its face-centre height, heading = yaw of
    the observed base_link in the observer's base_link (exact chain, hexagon only). With
    ``rigid_planar_fit`` the hexagon pose is then fitted in (x, y, theta) only, from
    ``rigid_yaw_seeds`` headings besides the 6-DOF and IPPE starts; when another local minimum with
    a different heading fits about as well (RMS ratio > ``ambiguity_ratio``), the heading variance is
    at least the squared heading gap."""
    hexagon = [f for f in faces if f.face.part == HEXAGON]
    part_faces = hexagon if hexagon else faces
    T_cam_part, rms = rigid_part_pose(part_faces, K, D)
    fit = None
    if hexagon and params.rigid_planar_fit:
        fit = fit_rigid_planar(hexagon, T_cam_part, theta_p_rad, hardware, K, D, params.planar_fit_iterations,
                               params.planar_fit_tolerance, params.rigid_yaw_seeds, params.ambiguity_ratio)
        T_cam_part, rms = fit.T_cam_part, fit.rms_px
    part = hardware.hexagon if hexagon else hardware.cube
    if hexagon:
        axis = np.array([hardware.axis_xy_m[0], hardware.axis_xy_m[1], part.center_z_m, 1.0])
    else:
        axis = np.array([0.0, 0.0, part.center_z_m - hardware.platform_z_m, 1.0])
    centre = (T_cam_part @ axis)[:3]
    heading = None
    if hexagon:
        heading = wrap_angle(yaw_of((base_camera(theta_p_rad, hardware) @ T_cam_part)[:3, :3]))
    est = _estimate(robot_id, "rigid", centre, heading, faces, theta_p_rad, hardware, params, rms)
    model = params.covariance.device_rigid
    if fit is not None and model.information_gain > 0.0:
        cov = rigid_information_covariance(hexagon, fit, theta_p_rad, hardware, K, D, model, params.covariance)
        if cov is not None:
            est.covariance = cov
    if fit is not None and fit.second_heading is not None and fit.rms_px > params.ambiguity_ratio * fit.second_rms_px:
        # another pose explains all corners about as well (a far one-face view): as likely as ours
        if model.information_gain > 0.0:
            gap = np.array([fit.second_pose[0] - fit.pose[0], fit.second_pose[1] - fit.pose[1],
                            angle_diff(fit.second_pose[2], fit.pose[2])])
            est.covariance = est.covariance + np.outer(gap, gap)      # along the line between the two minima
        else:
            est.covariance[2, 2] = max(est.covariance[2, 2], float(angle_diff(fit.second_heading, heading)) ** 2)
    return est
