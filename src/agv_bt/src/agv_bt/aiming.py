"""Where to point the camera at a landmark (SPEC Sec. 11 "Look towards Landmarks"), no ROS.

From the EKF pose of the robot (x, y, theta in map) and the landmark map of the scenario, each
landmark gets the platform angle theta_p that puts its diamond centre on the camera's optical
axis (using the exact camera chain ``agv_common.device.T_base_camera``, so a camera mounted off
the rotation axis is handled). A landmark is a candidate when that angle lies inside the servo
range, the diamond is close enough and is not seen too flat; among the candidates the best placed
is the one seen most squarely (the optical axis closest to the diamond's normal).
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common.angles import angle_diff, wrap_angle
from agv_common.device import T_base_camera
from agv_common.transforms import T_from_pose2d, inv_T

AIM_ITERATIONS = 6  # fixed-point steps of aim_angle; the mount offset is centimetres, 3 already reach 1e-6 rad


@dataclass(frozen=True)
class LandmarkAim:
    """The platform angle (rad) that looks at one landmark, and how well it would see it."""
    landmark_id: int
    theta_p_rad: float        # unclamped, wrapped to (-pi, pi]
    distance_m: float         # camera to diamond centre
    view_angle_rad: float     # between the diamond's normal and the line to the camera, >= 0


def point_in_base(pose, point_map):
    """A map point (3,) in base_link of a robot at planar ``pose`` (x, y, theta)."""
    p = np.append(np.asarray(point_map, dtype=float), 1.0)
    return (inv_T(T_from_pose2d(pose)) @ p)[:3]


def camera_bearing(point_base, theta_p_rad, hardware):
    """atan2(x, z) of a base_link point in the optical frame at platform angle theta_p, rad.

    The same quantity as ``DeviceDetection.bearing``: > 0 when the point is right of the axis.
    """
    p = inv_T(T_base_camera(theta_p_rad, hardware)) @ np.append(point_base, 1.0)
    return math.atan2(p[0], p[2])


def aim_angle(point_base, hardware):
    """Platform angle (rad, wrapped) whose optical axis passes through ``point_base`` (3,).

    Fixed-point iteration theta <- theta - bearing(theta), started at the point's azimuth from
    the rotation axis; exact when the camera sits on the axis.
    """
    ax, ay = hardware.axis_xy_m
    theta = math.atan2(point_base[1] - ay, point_base[0] - ax)
    for _ in range(AIM_ITERATIONS):
        theta = wrap_angle(theta - camera_bearing(point_base, theta, hardware))
    return theta


def landmark_aim(pose, landmark, hardware):
    """``LandmarkAim`` of one ``agv_common.config.Landmark`` from robot pose (x, y, theta)."""
    centre = (landmark.x, landmark.y, landmark.z)
    p_base = point_in_base(pose, centre)
    theta_p = aim_angle(p_base, hardware)
    camera_map = T_from_pose2d(pose) @ T_base_camera(theta_p, hardware)
    to_camera = camera_map[:3, 3] - np.asarray(centre)
    view = abs(angle_diff(math.atan2(to_camera[1], to_camera[0]), landmark.normal_yaw))
    return LandmarkAim(landmark.id, theta_p, float(np.linalg.norm(to_camera)), view)


def candidate_aims(pose, landmarks, hardware, limits_rad, max_distance_m, max_view_angle_rad):
    """``LandmarkAim`` of every landmark the camera can look at from ``pose``, best first.

    Candidates: needed angle inside ``limits_rad`` (min, max), distance <= ``max_distance_m``,
    view angle <= ``max_view_angle_rad``. Best: the optical axis closest to the diamond's normal
    (least view angle: the diamond is seen most squarely), then the nearest.
    """
    lo, hi = limits_rad
    aims = [landmark_aim(pose, landmark, hardware) for landmark in landmarks]
    aims = [a for a in aims
            if lo <= a.theta_p_rad <= hi and a.distance_m <= max_distance_m and a.view_angle_rad <= max_view_angle_rad]
    return sorted(aims, key=lambda a: (a.view_angle_rad, a.distance_m))
