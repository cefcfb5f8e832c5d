"""Rigid transforms in 2D and 3D as plain numpy arrays.

Conventions: ``T_a_b`` is the 4x4 homogeneous pose of frame b expressed in frame a, so a point
``p_b`` in b is ``T_a_b @ [p_b, 1]`` in a, and ``T_a_c = T_a_b @ T_b_c``.
A planar pose is a tuple ``(x, y, theta)`` in m, m, rad.
"""
import math

import numpy as np

from agv_common.angles import wrap_angle


def rot_z(yaw_rad):
    """Rotation matrix (3x3) about z by ``yaw_rad``."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_rpy(roll_rad, pitch_rad, yaw_rad):
    """Rotation matrix (3x3) R_z(yaw) R_y(pitch) R_x(roll) (fixed-axis x, then y, then z)."""
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    return rot_z(yaw_rad) @ ry @ rx


def rpy_of(R):
    """(roll, pitch, yaw) in rad of a rotation matrix, the inverse of ``rot_rpy`` (|pitch| < pi/2)."""
    return (math.atan2(R[2, 1], R[2, 2]), math.asin(max(-1.0, min(1.0, -R[2, 0]))), math.atan2(R[1, 0], R[0, 0]))


def make_T(R, t):
    """Homogeneous 4x4 from a 3x3 rotation and a translation of shape (3,)."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, dtype=float).reshape(3)
    return T


def inv_T(T):
    """Inverse of a rigid 4x4 transform (uses R' instead of a general inverse)."""
    R = T[:3, :3]
    return make_T(R.T, -R.T @ T[:3, 3])


def T_from_pose2d(pose, z_m=0.0):
    """4x4 of a planar pose ``(x, y, theta)`` lifted to height ``z_m``."""
    x, y, theta = pose
    return make_T(rot_z(theta), (x, y, z_m))


def pose2d_from_T(T):
    """Planar pose ``(x, y, yaw)`` of a 4x4 whose z axis is (nearly) vertical."""
    return (float(T[0, 3]), float(T[1, 3]), yaw_of(T[:3, :3]))


def yaw_of(R):
    """Heading of the x axis of rotation ``R`` projected on the xy plane, rad."""
    return math.atan2(R[1, 0], R[0, 0])


def compose2d(a, b):
    """Planar pose ``b`` (given in frame a) expressed in a's parent: a (+) b."""
    ax, ay, ath = a
    bx, by, bth = b
    c, s = math.cos(ath), math.sin(ath)
    return (ax + c * bx - s * by, ay + s * bx + c * by, wrap_angle(ath + bth))


def inverse2d(a):
    """Inverse planar pose: ``compose2d(inverse2d(a), a) == (0, 0, 0)``."""
    ax, ay, ath = a
    c, s = math.cos(ath), math.sin(ath)
    return (-c * ax - s * ay, s * ax - c * ay, wrap_angle(-ath))


def relative2d(a, b):
    """Pose of ``b`` in the frame of ``a`` (both in the same parent frame)."""
    return compose2d(inverse2d(a), b)


def upright_face_rotation(normal_yaw_rad):
    """Rotation of an upright face whose outward normal has heading ``normal_yaw_rad``.

    The face frame is OpenCV's marker frame (SPEC Sec. 2): z out of the face, y up (+z of the
    parent), x = y cross z, which is to the right of a viewer looking at the face.
    Columns are the face axes expressed in the parent frame.
    """
    z_axis = np.array([math.cos(normal_yaw_rad), math.sin(normal_yaw_rad), 0.0])
    y_axis = np.array([0.0, 0.0, 1.0])
    x_axis = np.cross(y_axis, z_axis)
    return np.column_stack([x_axis, y_axis, z_axis])


def quaternion_from_yaw(yaw_rad):
    """Quaternion (x, y, z, w) of a rotation about z."""
    return (0.0, 0.0, math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0))


def yaw_from_quaternion(x, y, z, w):
    """Heading (rad) of the x axis of the rotation given by quaternion (x, y, z, w)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


#: Rows/columns of (x, y, yaw) in a 6 x 6 ROS pose covariance (x, y, z, roll, pitch, yaw), and of
#: (linear x, angular z) in a twist covariance.
POSE_INDEX = (0, 1, 5)
TWIST_INDEX = (0, 5)


def covariance6(P_block, index, unobserved_variance):
    """A row-major 6 x 6 ROS covariance (36 floats) holding ``P_block`` at rows/columns ``index`` and
    ``unobserved_variance`` on the other diagonal entries (what a planar estimate does not observe:
    large, so rviz and robot_localization's 2D mode treat those dimensions as unknown)."""
    C = np.diag(np.full(6, float(unobserved_variance)))
    block = np.asarray(P_block, float)
    C[np.ix_(index, index)] = block
    return C.reshape(36).tolist()


def pose3_covariance(cov36):
    """The (x, y, yaw) 3 x 3 block of a row-major 6 x 6 ROS pose covariance."""
    C = np.asarray(cov36, dtype=float).reshape(6, 6)
    return C[np.ix_(POSE_INDEX, POSE_INDEX)]


def covariance_ellipse(cov_xy, n_sigma=2.0):
    """(major_m, minor_m, angle_rad) of the n-sigma ellipse of a (2, 2) position covariance: the full
    axis lengths (2 n sqrt(eigenvalue)) and the major axis' direction in the covariance's frame."""
    cov = np.asarray(cov_xy, float).reshape(2, 2)
    values, vectors = np.linalg.eigh(0.5 * (cov + cov.T))
    values = np.clip(values, 0.0, None)
    major, minor = (2.0 * n_sigma * math.sqrt(v) for v in (values[1], values[0]))
    return major, minor, math.atan2(vectors[1, 1], vectors[0, 1])
