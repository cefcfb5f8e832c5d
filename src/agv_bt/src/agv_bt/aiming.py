"""Where to point the camera at a landmark (SPEC Sec. 11 "Look towards Landmarks"), no ROS.

From the EKF pose of the robot (x, y, theta in map) and the landmark map of the scenario, each
landmark gets the platform angle theta_p that puts its diamond centre on the camera's optical
axis (using the exact camera chain ``agv_common.device.T_base_camera``, so a camera mounted off
the rotation axis is handled). A landmark is a candidate when that angle lies inside the servo
range, the diamond is close enough, is not seen too flat and, when its size is given, fits the
image whole at that angle (all four outer corners of its 3 x 3 squares project at least a margin
inside the pinhole image: a diamond too close to the camera is cut by the image border and gives no
fix); among the candidates the best placed is the one seen most squarely (the optical axis closest
to the diamond's normal).
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common.angles import angle_diff, wrap_angle
from agv_common.device import T_base_camera, T_map_landmark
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


def diamond_corners_map(landmark, side_m):
    """The four outer corners (4, 3) of a diamond of side ``side_m`` (m) in map: its frame
    (agv_common.device.T_map_landmark: z out of the face, y up) at +-side/2 in x and y."""
    h = 0.5 * side_m
    local = np.array([[-h, -h, 0.0, 1.0], [h, -h, 0.0, 1.0], [h, h, 0.0, 1.0], [-h, h, 0.0, 1.0]])
    return (T_map_landmark(landmark) @ local.T).T[:, :3]


def diamond_fits(pose, landmark, theta_p_rad, hardware, side_m, margin_px):
    """Whether the whole diamond (side ``side_m``, m) projects at least ``margin_px`` inside the image of the
    camera at platform angle ``theta_p_rad`` from robot ``pose`` (pinhole of robot.yaml's intrinsics; the
    lens distortion moves a corner by a few px at most at the margins this is used with)."""
    cam = hardware.camera
    camera_map = T_from_pose2d(pose) @ T_base_camera(theta_p_rad, hardware)
    corners = inv_T(camera_map) @ np.vstack([diamond_corners_map(landmark, side_m).T, np.ones(4)])
    z = corners[2]
    if np.any(z <= 1e-6):
        return False
    u = cam.fx_px * corners[0] / z + cam.cx_px
    v = cam.fy_px * corners[1] / z + cam.cy_px
    return bool(np.all((u >= margin_px) & (u <= cam.width_px - 1 - margin_px)
                       & (v >= margin_px) & (v <= cam.height_px - 1 - margin_px)))


def candidate_aims(pose, landmarks, hardware, limits_rad, max_distance_m, max_view_angle_rad, diamond_side_m=None,
                   fit_margin_px=0.0):
    """``LandmarkAim`` of every landmark the camera can look at from ``pose``, best first.

    Candidates: needed angle inside ``limits_rad`` (min, max), distance <= ``max_distance_m``,
    view angle <= ``max_view_angle_rad`` and, when ``diamond_side_m`` (m) is given, the whole diamond in
    the image with ``fit_margin_px`` to spare (``diamond_fits``). Best: the optical axis closest to the
    diamond's normal (least view angle: the diamond is seen most squarely), then the nearest.
    """
    lo, hi = limits_rad
    by_id = {landmark.id: landmark for landmark in landmarks}
    aims = [landmark_aim(pose, landmark, hardware) for landmark in landmarks]
    aims = [a for a in aims
            if lo <= a.theta_p_rad <= hi and a.distance_m <= max_distance_m and a.view_angle_rad <= max_view_angle_rad
            and (diamond_side_m is None
                 or diamond_fits(pose, by_id[a.landmark_id], a.theta_p_rad, hardware, diamond_side_m, fit_margin_px))]
    return sorted(aims, key=lambda a: (a.view_angle_rad, a.distance_m))
