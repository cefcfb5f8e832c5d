"""Device calibration: where each printed marker really sits on its face, from images of the
device taken from many poses by a camera whose pose is known (no ROS).

The observer's camera pose comes from OptiTrack and its calibrated chain, the device's robot pose
from OptiTrack and its platform angle from its servo. A marker's corners X_k (its own frame) are
seen at T_cam_map T_map_face(nominal, device.device_faces without offsets) T_offset(q) X_k;
q = (dx, dy, dz, roll, pitch, yaw) in the nominal face frame minimises the reprojection error
over every view of that marker (Gauss-Newton from zero), on the corners agv_aruco's pipeline
refines (``corner_detector``: the detector's own corners; OpenCV's sub-pixel corners alone left
the offsets 0.1-0.2 mm and up to 1.3 deg further off, docs/BENCHMARKS.md). The offsets are
written to robot.yaml's ``device.marker_offsets``, which agv_common.device.device_faces applies
for the detector.

Servo zero (``servo_zero``): the cube turns with the platform, at the reported angle plus the
servo's zero error delta, so every cube marker's fitted offset carries the same rotation by delta
about the platform axis on top of its own placement error. delta is the mean of the cube markers'
rotations about the platform axis (their placement yaws average out: the error of the mean is
their spread / sqrt(faces)); the cube offsets are then re-expressed relative to the corrected zero
(T_face_marker = inv(T_face) R_z(-delta) T_face T_face_marker_fitted). The hexagon is fixed to the
body and does not see delta. From the robot's own camera delta cannot be told from the mount yaw
(calibrate_mount fits their sum), so this is where it is measured (docs/CALIBRATION.md).
"""
import dataclasses
from dataclasses import dataclass

import numpy as np

from agv_common import device
from agv_common.transforms import T_from_pose2d, inv_T, make_T, rot_z, rpy_of

from agv_lab.calibration import lsq


@dataclass(frozen=True)
class MarkerOffset:
    marker_id: int
    offset: tuple            # dx, dy, dz (m), roll, pitch, yaw (rad) in the nominal face frame
    views: int
    rms_px: float
    std: tuple


def bare_hardware(hardware):
    """``hardware`` with its markers as designed and the servo zero at the reported angle (the fit
    is relative to what the target's servo reports; ``hardware`` may be the observer's file)."""
    return dataclasses.replace(hardware, marker_offsets=(),
                               servo=dataclasses.replace(hardware.servo, zero_offset_rad=0.0))


def _nominal_faces(robot_id, hardware):
    return {f.marker_id: f for f in device.device_faces(robot_id, bare_hardware(hardware))}


def corner_detector(robot_id, hardware, aruco_params=None):
    """agv_aruco's VisionPipeline for robot ``robot_id``'s device markers alone (no landmarks, no
    observer of its own): its ``marker_corners`` are the corners the detector estimates from (OpenCV's
    sub-pixel corners, then the edge-line and pattern refinement of aruco.yaml's detector.*), so the
    offsets are fitted to what the detector will see. ``aruco_params``: agv_aruco.params (default:
    agv_aruco's aruco.yaml)."""
    from agv_aruco.params import load_params
    from agv_aruco.pipeline import VisionPipeline
    return VisionPipeline(aruco_params or load_params(), 0, bare_hardware(hardware), None, robot_ids=(robot_id,))


def marker_observations(views, robot_id, hardware, aruco_params=None):
    """{marker id: [(T_cam_face nominal, image corners (4, 2))]} from ``views``: [(T_map_camera of
    the observer, gray image, device robot pose2d in map, its platform angle rad)]; the corners are
    the detector's (``corner_detector``)."""
    det = corner_detector(robot_id, hardware, aruco_params)
    faces = _nominal_faces(robot_id, hardware)
    bare = bare_hardware(hardware)
    out = {mid: [] for mid in faces}
    for T_map_camera, image, pose2d, theta_p in views:
        seen = det.marker_corners(image)[0].get(robot_id, ())
        T_cam_base = inv_T(np.asarray(T_map_camera, dtype=float)) @ T_from_pose2d(pose2d)
        for mid, c in seen:
            face = faces.get(int(mid))
            if face is not None:
                out[face.marker_id].append((T_cam_base @ device.T_base_face(face, theta_p, bare),
                                            np.asarray(c, dtype=float).reshape(4, 2)))
    return out


def _fit(seen, corners, K, D):
    """(q, rms, std) of one marker's offset over its views ``seen`` [(T_cam_face, corners px)]."""
    def residual(q):
        T_offset = device.marker_offset_T(q)
        return np.concatenate([lsq.reprojection(T_cam_face @ T_offset, corners, img, K, D) for T_cam_face, img in seen])
    return lsq.gauss_newton(residual, np.zeros(6))


def _view_rms(q, seen, corners, K, D):
    T_offset = device.marker_offset_T(q)
    return np.array([np.sqrt(np.mean(lsq.reprojection(T_cam_face @ T_offset, corners, img, K, D) ** 2))
                     for T_cam_face, img in seen])


def calibrate_markers(views, robot_id, hardware, K, D, min_views=3, outlier_px=1.0, outlier_ratio=3.0,
                      aruco_params=None):
    """[MarkerOffset] of every marker of robot ``robot_id`` seen in at least ``min_views`` views
    (corners of agv_aruco's pipeline with ``aruco_params``, ``corner_detector``).

    Views whose corners fit worse than ``outlier_ratio`` times the median view and ``outlier_px``
    after a first fit (a corner cut by an edge-on view or a partial occlusion) are dropped once
    and the marker is fitted again."""
    obs = marker_observations(views, robot_id, hardware, aruco_params)
    out = []
    for mid, seen in sorted(obs.items()):
        if len(seen) < min_views:
            continue
        corners = device.marker_corners_local(_nominal_faces(robot_id, hardware)[mid].marker_size_m)
        q, rms, std = _fit(seen, corners, K, D)
        per_view = _view_rms(q, seen, corners, K, D)
        keep = per_view <= max(outlier_px, outlier_ratio * float(np.median(per_view)))
        if not keep.all() and keep.sum() >= min_views:
            seen = [v for v, k in zip(seen, keep) if k]
            q, rms, std = _fit(seen, corners, K, D)
        out.append(MarkerOffset(mid, tuple(float(v) for v in q), len(seen), rms, std))
    return out


@dataclass(frozen=True)
class ServoZero:
    zero_offset_rad: float       # platform angle = reported angle + this
    std_rad: float               # the cube markers' rotation spread / sqrt(markers) (placement yaw errors)
    markers: int
    rotations_rad: tuple         # each cube marker's fitted rotation about the platform axis


def _about_axis(face, offset):
    """A cube marker's fitted rotation about the platform axis (z of platform_link), rad."""
    R = face.T_part_face[:3, :3] @ device.marker_offset_T(offset)[:3, :3] @ face.T_part_face[:3, :3].T
    return float(np.arctan2(R[1, 0], R[0, 0]))


def servo_zero(offsets, robot_id, hardware, min_markers=2):
    """ServoZero from the fitted offsets ([MarkerOffset], fitted at the reported angle) of robot
    ``robot_id``'s cube markers, or None with fewer than ``min_markers`` of them."""
    faces = _nominal_faces(robot_id, hardware)
    rot = [_about_axis(faces[m.marker_id], m.offset) for m in offsets if faces[m.marker_id].part == device.CUBE]
    if len(rot) < min_markers:
        return None
    zero = float(np.mean(rot))
    return ServoZero(zero, float(np.std(rot, ddof=1) / np.sqrt(len(rot))), len(rot), tuple(rot))


def relative_to_zero(offsets, robot_id, hardware, zero_rad):
    """``offsets`` with the cube markers' re-expressed for a platform turned by ``zero_rad`` more
    than reported: T_face_marker = inv(T_face) R_z(-zero) T_face T_face_marker (hexagon unchanged)."""
    faces = _nominal_faces(robot_id, hardware)
    back = make_T(rot_z(-zero_rad), np.zeros(3))
    out = []
    for m in offsets:
        face = faces[m.marker_id]
        if face.part == device.CUBE:
            T = inv_T(face.T_part_face) @ back @ face.T_part_face @ device.marker_offset_T(m.offset)
            m = dataclasses.replace(m, offset=tuple(float(v) for v in np.r_[T[:3, 3], rpy_of(T[:3, :3])]))
        out.append(m)
    return out
