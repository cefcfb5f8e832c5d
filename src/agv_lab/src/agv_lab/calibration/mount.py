"""Camera mount and servo zero: the optical frame's pose on the platform from a robot turning its
platform in front of surveyed landmarks, its base pose from OptiTrack (no ROS).

The camera sees map points X (the landmarks' marker corners) through
T_map_camera = T_map_base (OptiTrack) T_base_platform(theta_reported) T_platform_camera(q),
q = (mount x, y, z in platform_link, roll, pitch, yaw about its axes). A servo zero offset
delta turns the platform by delta about its own z before the mount, which is exactly a mount
rotated by delta about that axis (position and yaw): from the robot's own camera the two are one
camera yaw, so q's yaw is servo zero + mount yaw, and q's position the mount position turned by
the servo zero, when the platform chain is at the reported angle (``servo.zero_offset_rad`` 0).
With robot.yaml's zero measured (calibrate_device: the cube's common rotation), T_base_platform
turns by reported + zero and q is the mount alone; ``without_servo_zero`` splits a fitted sum.
q minimises the reprojection error over all views (Gauss-Newton from robot.yaml's
mount), which makes the robot's own camera chain exact; it is written to robot.yaml as
``camera.mount_xyz_m`` and ``camera.mount_rpy_rad``.
"""
from dataclasses import dataclass

import numpy as np

from agv_common import device
from agv_common.transforms import inv_T, make_T, rot_rpy

from agv_lab.calibration import lsq, survey


@dataclass(frozen=True)
class MountCalibration:
    mount_xyz_m: tuple
    mount_rpy_rad: tuple         # yaw = servo zero + mount yaw (see the module docstring)
    views: int
    rms_px: float
    std: tuple                   # 1-sigma of (x, y, z, roll, pitch, yaw)


def T_platform_camera(q):
    return make_T(rot_rpy(*q[3:6]) @ device.R_PLATFORM_OPTICAL, q[:3])


def mount_observations(views, landmark_set):
    """[(T_map_platform, map points (N, 3), image points (N, 2))] from ``views``:
    [(T_map_platform 4x4 from OptiTrack and the reported platform angle, gray image)]."""
    det = survey.detector(landmark_set.dictionary)
    T_map_lm = {lm.id: device.T_map_landmark(lm) for lm in landmark_set.items}
    out = []
    for T_map_platform, image in views:
        for lm_id, (obj, img) in survey.landmark_corners(image, landmark_set, det).items():
            T = T_map_lm[lm_id]
            out.append((np.asarray(T_map_platform, dtype=float), obj @ T[:3, :3].T + T[:3, 3], img))
    return out


def calibrate_mount(views, landmark_set, hardware, K, D, min_observations=6):
    """MountCalibration from views (see mount_observations), starting at robot.yaml's mount."""
    obs = mount_observations(views, landmark_set)
    if len(obs) < min_observations:
        raise ValueError("only %d landmark observations (%d needed): turn the platform in front of the landmarks"
                         % (len(obs), min_observations))
    T_platform_map = [(inv_T(T), X, u) for T, X, u in obs]

    def residual(q):
        T_camera_platform = inv_T(T_platform_camera(q))
        return np.concatenate([lsq.reprojection(T_camera_platform @ T_pm, X, u, K, D) for T_pm, X, u in T_platform_map])

    cam = hardware.camera
    q, rms, std = lsq.gauss_newton(residual, np.r_[cam.mount_xyz_m, cam.mount_rpy_rad])
    return MountCalibration(tuple(float(v) for v in q[:3]), tuple(float(v) for v in q[3:]), len(obs), rms, std)


def without_servo_zero(mount_xyz_m, mount_rpy_rad, zero_rad):
    """The mount (xyz, rpy) once the platform is known to turn ``zero_rad`` more than reported
    (servo.zero_offset_rad): T_platform_camera = R_z(-zero) T_platform_camera_fitted, which keeps
    the robot's own camera chain T_base_platform(theta + zero) T_platform_camera as it was: the
    yaw loses the zero, the position turns back by it (rot_rpy is R_z(yaw) R_y R_x)."""
    c, s = np.cos(zero_rad), np.sin(zero_rad)
    x, y, z = mount_xyz_m
    roll, pitch, yaw = mount_rpy_rad
    return (float(c * x + s * y), float(-s * x + c * y), float(z)), (float(roll), float(pitch), float(yaw - zero_rad))
