"""Geometry of the rotating ArUco device, the diamond landmarks and the camera (SPEC Secs. 1-2).

The simulator renders exactly these faces and the vision package detects exactly these, so both
import them from here. Frames (REP 103): ``base_link`` on the floor under the axle centre, x
forward; ``platform_link`` turned about z by theta_p on the device axis; the optical frame of the
camera z forward, x right, y down.
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common.angles import wrap_angle
from agv_common.transforms import make_T, rot_rpy, rot_z, upright_face_rotation

HEXAGON = "hexagon"  # part 1, fixed to the robot body
CUBE = "cube"        # part 3, turns with the platform
HEXAGON_FACES = 6
CUBE_FACES = 4

# Rotation of the optical frame in platform_link: z_opt = +x, x_opt = -y, y_opt = -z.
R_PLATFORM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Face:
    """One marker face of a device.

    ``T_part_face`` is the marker frame (OpenCV: x right, y up, z out of the face) in the frame
    of its part: ``base_link`` for the hexagon, ``platform_link`` for the cube.
    ``normal_yaw`` is alpha_k of SPEC Sec. 5, the face's outward-normal heading in that frame.
    ``T_face_marker``: the printed marker's pose in the nominal face frame (its calibrated
    ``marker_offsets`` entry), None when it sits as designed; ``T_part_face`` includes it.
    """
    marker_id: int
    part: str
    index: int            # 1..6 on the hexagon, 7..10 on the cube (the ID offset)
    normal_yaw: float
    marker_size_m: float
    apothem_m: float
    T_part_face: np.ndarray
    T_face_marker: object = None


def marker_id_range(robot_id, ids_per_robot=10):
    """Marker IDs owned by robot ``robot_id`` (k = 1..): 10(k-1)+1 .. 10(k-1)+10."""
    first = ids_per_robot * (robot_id - 1) + 1
    return range(first, first + ids_per_robot)


def robot_of_marker(marker_id, ids_per_robot=10):
    """(robot_id, face index 1..10) owning a device marker ID, or None for any other ID."""
    if marker_id < 1:
        return None
    robot_id = (marker_id - 1) // ids_per_robot + 1
    index = marker_id - ids_per_robot * (robot_id - 1)
    if index > HEXAGON_FACES + CUBE_FACES:
        return None
    return robot_id, index


def face_normal_yaw(index):
    """alpha_k: outward-normal heading of face ``index`` in its part's frame (SPEC Sec. 2).

    Face 1 looks backwards (pi); faces 2..6 follow counter-clockwise every 60 deg. Cube face 7
    looks backwards; 8..10 follow counter-clockwise every 90 deg.
    """
    if 1 <= index <= HEXAGON_FACES:
        return wrap_angle(math.pi + (index - 1) * math.radians(60.0))
    if HEXAGON_FACES < index <= HEXAGON_FACES + CUBE_FACES:
        return wrap_angle(math.pi + (index - HEXAGON_FACES - 1) * math.radians(90.0))
    raise ValueError("face index must be 1..10, got %r" % index)


def marker_offset_T(offset):
    """4x4 of a marker's placement error (dx, dy, dz, roll, pitch, yaw) in its nominal face frame."""
    return make_T(rot_rpy(*offset[3:6]), offset[:3])


def device_faces(robot_id, hardware):
    """The ten faces of robot ``robot_id``'s device, from ``RobotHardware`` (config.py).

    A face whose marker has a calibrated ``hardware.marker_offsets`` entry gets the marker's
    measured pose: the nominal face frame times the offset (device calibration)."""
    faces = []
    ax, ay = hardware.axis_xy_m
    for index in range(1, HEXAGON_FACES + CUBE_FACES + 1):
        is_hexagon = index <= HEXAGON_FACES
        part = hardware.hexagon if is_hexagon else hardware.cube
        alpha = face_normal_yaw(index)
        normal = np.array([math.cos(alpha), math.sin(alpha), 0.0])
        if is_hexagon:
            centre = np.array([ax, ay, part.center_z_m]) + part.apothem_m * normal
        else:  # platform_link sits on the axis at platform_z_m
            centre = np.array([0.0, 0.0, part.center_z_m - hardware.platform_z_m]) + part.apothem_m * normal
        marker_id = marker_id_range(robot_id, hardware.ids_per_robot)[index - 1]
        T_part_face = make_T(upright_face_rotation(alpha), centre)
        offset = hardware.marker_offset(marker_id)
        T_face_marker = None if offset is None else marker_offset_T(offset)
        if T_face_marker is not None:
            T_part_face = T_part_face @ T_face_marker
        faces.append(Face(marker_id, HEXAGON if is_hexagon else CUBE, index, alpha, part.marker_size_m,
                          part.apothem_m, T_part_face, T_face_marker))
    return faces


def marker_corners_local(marker_size_m):
    """Corners of a square marker in its own frame, OpenCV order: TL, TR, BR, BL (4, 3)."""
    h = marker_size_m / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def T_base_platform(theta_p_rad, hardware):
    """``platform_link`` in ``base_link`` for the platform angle theta_p the servo reports (rad, CCW
    positive): turned by theta_p + ``servo.zero_offset_rad`` (the measured zero error, 0 as designed)."""
    ax, ay = hardware.axis_xy_m
    return make_T(rot_z(theta_p_rad + hardware.servo.zero_offset_rad), (ax, ay, hardware.platform_z_m))


def T_platform_camera(hardware):
    """The camera's optical frame in ``platform_link`` (static: ``camera.mount_xyz_m`` and the
    calibrated ``camera.mount_rpy_rad`` about platform_link's axes, zeros as designed)."""
    cam = hardware.camera
    return make_T(rot_rpy(*cam.mount_rpy_rad) @ R_PLATFORM_OPTICAL, cam.mount_xyz_m)


def T_base_camera(theta_p_rad, hardware):
    """The optical frame in ``base_link`` at platform angle theta_p."""
    return T_base_platform(theta_p_rad, hardware) @ T_platform_camera(hardware)


def T_base_face(face, theta_p_rad, hardware):
    """A device face's marker frame in its own robot's ``base_link``."""
    if face.part == HEXAGON:
        return face.T_part_face
    return T_base_platform(theta_p_rad, hardware) @ face.T_part_face


def camera_matrix(camera):
    """K (3x3) and D of ``config.Camera``."""
    K = np.array([[camera.fx_px, 0.0, camera.cx_px], [0.0, camera.fy_px, camera.cy_px], [0.0, 0.0, 1.0]])
    return K, np.array(camera.distortion, dtype=float)


# ----------------------------------------------------------------------------- landmarks

def T_map_landmark(landmark):
    """Pose of a diamond's centre in map (``config.Landmark``): z out of the face, y up."""
    return make_T(upright_face_rotation(landmark.normal_yaw), (landmark.x, landmark.y, landmark.z))


def diamond_side_m(landmark_set):
    """Outer side of a 3x3 ChArUco diamond, m."""
    return 3.0 * landmark_set.square_length_m


def diamond_inner_corners_local(landmark_set):
    """The four inner chessboard corners of a diamond in its own frame (4, 3).

    Order: the texture's top-left, top-right, bottom-right, bottom-left inner corner (x right,
    y up, z out), which is the order OpenCV's diamond detector reports for images made by
    ``textures.diamond_texture`` (checked in test_textures.py).
    """
    h = landmark_set.square_length_m / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
