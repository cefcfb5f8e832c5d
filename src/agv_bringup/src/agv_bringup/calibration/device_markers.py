"""Device calibration: where each printed marker really sits on its face, from images of the
device taken from many poses by a camera whose pose is known (no ROS).

The observer's camera pose comes from OptiTrack and its calibrated chain, the device's robot pose
from OptiTrack and its platform angle from its servo. A marker's corners X_k (its own frame) are
seen at T_cam_map T_map_face(nominal, device.device_faces without offsets) T_offset(q) X_k;
q = (dx, dy, dz, roll, pitch, yaw) in the nominal face frame minimises the reprojection error
over every view of that marker (Gauss-Newton from zero). The offsets are written to robot.yaml's
``device.marker_offsets``, which agv_common.device.device_faces applies for the detector.
"""
import dataclasses
from dataclasses import dataclass

import numpy as np

from agv_common import device
from agv_common.transforms import T_from_pose2d, inv_T

from agv_bringup.calibration import lsq, survey


@dataclass(frozen=True)
class MarkerOffset:
    marker_id: int
    offset: tuple            # dx, dy, dz (m), roll, pitch, yaw (rad) in the nominal face frame
    views: int
    rms_px: float
    std: tuple


def _nominal_faces(robot_id, hardware):
    return {f.marker_id: f for f in device.device_faces(robot_id, dataclasses.replace(hardware, marker_offsets=()))}


def marker_observations(views, robot_id, hardware, dictionary_name="DICT_5X5_1000"):
    """{marker id: [(T_cam_face nominal, image corners (4, 2))]} from ``views``: [(T_map_camera of
    the observer, gray image, device robot pose2d in map, its platform angle rad)]."""
    det = survey.detector(dictionary_name)
    faces = _nominal_faces(robot_id, hardware)
    out = {mid: [] for mid in faces}
    for T_map_camera, image, pose2d, theta_p in views:
        corners, ids, _ = det.detectMarkers(image)
        if ids is None:
            continue
        T_cam_base = inv_T(np.asarray(T_map_camera, dtype=float)) @ T_from_pose2d(pose2d)
        for c, mid in zip(corners, ids.ravel()):
            face = faces.get(int(mid))
            if face is not None:
                out[face.marker_id].append((T_cam_base @ device.T_base_face(face, theta_p, hardware),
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


def calibrate_markers(views, robot_id, hardware, K, D, min_views=3, outlier_px=1.0, outlier_ratio=3.0):
    """[MarkerOffset] of every marker of robot ``robot_id`` seen in at least ``min_views`` views.

    Views whose corners fit worse than ``outlier_ratio`` times the median view and ``outlier_px``
    after a first fit (a corner cut by an edge-on view or a partial occlusion) are dropped once
    and the marker is fitted again."""
    obs = marker_observations(views, robot_id, hardware)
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
