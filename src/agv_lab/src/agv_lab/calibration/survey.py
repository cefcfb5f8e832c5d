"""Landmark survey: each diamond's pose in map by least squares over many views whose camera
poses are known (OptiTrack, or the simulator's truth) (no ROS).

Per view the diamond's ArUco markers are detected (sub-pixel corners); a landmark's pose
p = (x, y, z, yaw of its normal) in map (upright on the wall, as the scenario's landmark block
holds it) minimises the reprojection error of all its marker corners over all views,
sum_v sum_k |pi(K, D, T_cam_map,v T_map_lm(p) X_k) - u_vk|^2, by Gauss-Newton from the mean of the
per-view PnP poses. The result is written as the scenario's landmark block.
"""
import math
from dataclasses import dataclass

import cv2
import numpy as np

from agv_aruco.landmarks import diamond_marker_corners_local

from agv_lab.calibration import lsq
from agv_common import device, textures
from agv_common.angles import wrap_angle
from agv_common.transforms import T_from_pose2d, inv_T, make_T, upright_face_rotation

MIN_MARKERS = 2          # a view counts for a landmark once this many of its markers are seen


@dataclass(frozen=True)
class SurveyedLandmark:
    id: int
    x: float
    y: float
    z: float
    normal_yaw: float
    views: int
    rms_px: float
    std: tuple               # 1-sigma of (x, y, z, yaw) from the residuals and the Jacobian


def detector(dictionary_name):
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return cv2.aruco.ArucoDetector(textures.dictionary(dictionary_name), params)


def landmark_corners(image, landmark_set, det):
    """{landmark id: (object points (N, 3) in the diamond frame, image points (N, 2))} of the
    diamonds with at least MIN_MARKERS markers detected in ``image``."""
    corners, ids, _ = det.detectMarkers(image)
    if ids is None:
        return {}
    owner = {mid: (lm, k) for lm in landmark_set.items for k, mid in enumerate(lm.marker_ids)}
    seen = {}
    for c, mid in zip(corners, ids.ravel()):
        if int(mid) in owner:
            lm, k = owner[int(mid)]
            seen.setdefault(lm.id, (lm, []))[1].append((k, np.asarray(c, dtype=float).reshape(4, 2)))
    out = {}
    for lm_id, (lm, marks) in seen.items():
        if len(marks) >= MIN_MARKERS:
            local = diamond_marker_corners_local(landmark_set, lm.marker_ids)
            out[lm_id] = (np.vstack([local[k] for k, _ in marks]), np.vstack([c for _, c in marks]))
    return out


def observations(views, landmark_set, K=None, D=None):
    """{landmark id: [(T_cam_map, object points (N, 3) in the diamond frame, image points (N, 2), K, D)]}
    from ``views``: [(T_map_camera 4x4, gray image)] taken with the camera K, D, or [(T_map_camera,
    gray image, K, D)] of cameras of their own (several robots)."""
    det = detector(landmark_set.dictionary)
    out = {lm.id: [] for lm in landmark_set.items}
    for view in views:
        T_map_camera, image = view[:2]
        K_v, D_v = (view[2], view[3]) if len(view) == 4 else (K, D)
        K_v, D_v = np.asarray(K_v, dtype=float), np.asarray(D_v, dtype=float)
        T_cam_map = inv_T(np.asarray(T_map_camera, dtype=float))
        for lm_id, (obj, img) in landmark_corners(image, landmark_set, det).items():
            out[lm_id].append((T_cam_map, obj, img, K_v, D_v))
    return out


def _T_map_lm(p):
    return make_T(upright_face_rotation(p[3]), p[:3])


def _residuals(p, obs):
    T = _T_map_lm(p)
    return np.concatenate([lsq.reprojection(T_cam_map @ T, obj, img, K, D) for T_cam_map, obj, img, K, D in obs])


def _initial(obs):
    """Mean of the per-view PnP poses in map (x, y, z, normal yaw)."""
    poses = []
    for T_cam_map, obj, img, K, D in obs:
        ok, rvec, tvec = cv2.solvePnP(obj, img, K, D, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            continue
        R, _ = cv2.Rodrigues(rvec)
        T_map_lm = inv_T(T_cam_map) @ make_T(R, tvec.ravel())
        normal = T_map_lm[:3, 2]
        poses.append(np.r_[T_map_lm[:3, 3], math.atan2(normal[1], normal[0])])
    if not poses:
        raise ValueError("no view gave a pose")
    poses = np.array(poses)
    yaw = math.atan2(np.sin(poses[:, 3]).mean(), np.cos(poses[:, 3]).mean())
    return np.r_[np.median(poses[:, :3], axis=0), yaw]


def survey_landmark(obs):
    """(pose p, views, rms px, std) of one landmark from its observations (Gauss-Newton)."""
    p, rms, std = lsq.gauss_newton(lambda q: _residuals(q, obs), _initial(obs))
    p[3] = wrap_angle(p[3])
    return p, len(obs), rms, std


def survey(views, landmark_set, K=None, D=None, min_views=3):
    """[SurveyedLandmark] of every landmark seen in at least ``min_views`` views; ValueError naming
    the landmarks seen too rarely. ``views`` as for ``observations`` (K, D: of views without their own)."""
    obs = observations(views, landmark_set, K, D)
    missing = [lm_id for lm_id, o in obs.items() if len(o) < min_views]
    if missing:
        raise ValueError("landmark(s) %s seen in fewer than %d views: record views of each" % (missing, min_views))
    out = []
    for lm in landmark_set.items:
        p, n, rms, std = survey_landmark(obs[lm.id])
        out.append(SurveyedLandmark(lm.id, float(p[0]), float(p[1]), float(p[2]), float(p[3]), n, rms, std))
    return out


def landmark_block(scenario_dict, surveyed):
    """The scenario's ``landmarks.items`` with the surveyed poses (ids and marker ids kept)."""
    by_id = {s.id: s for s in surveyed}
    items = []
    for item in scenario_dict["landmarks"]["items"]:
        s = by_id.get(int(item["id"]))
        new = dict(item)
        if s is not None:
            new.update({"x": round(s.x, 5), "y": round(s.y, 5), "z": round(s.z, 5),
                        "normal_yaw": round(s.normal_yaw, 6)})
        items.append(new)
    return items


def camera_pose(pose2d, theta_p_rad, hardware):
    """T_map_camera of a robot at ``pose2d`` (OptiTrack) with platform angle theta_p (robot.yaml chain)."""
    return T_from_pose2d(pose2d) @ device.T_base_camera(theta_p_rad, hardware)
