"""Tests of the shared geometry and configuration (agv_common)."""
import math

import numpy as np
import pytest

from agv_common import config, device, transforms
from agv_common.angles import angle_diff, wrap_angle
from agv_common.transforms import (compose2d, inv_T, inverse2d, make_T, pose2d_from_T, relative2d, rot_z,
                                   T_from_pose2d, upright_face_rotation, yaw_from_quaternion, quaternion_from_yaw)


@pytest.fixture(scope="module")
def hardware():
    return config.load_robot(config.default_paths()["robot"])


@pytest.fixture(scope="module")
def scenario():
    return config.load_scenario(config.default_paths()["scenario"])


def test_wrap_angle_range_and_pi():
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    values = wrap_angle(np.linspace(-20, 20, 1001))
    assert np.all(values > -math.pi) and np.all(values <= math.pi)
    assert angle_diff(math.radians(179), math.radians(-179)) == pytest.approx(math.radians(-2))


def test_se2_compose_inverse_roundtrip():
    a, b = (1.0, 2.0, 0.7), (-0.3, 0.5, 2.9)
    c = compose2d(a, b)
    assert relative2d(a, c) == pytest.approx(b)
    assert compose2d(inverse2d(a), a) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert pose2d_from_T(T_from_pose2d(a) @ T_from_pose2d(b)) == pytest.approx(c)


def test_inverse_transform():
    T = make_T(rot_z(0.3) @ upright_face_rotation(1.0), (1, 2, 3))
    assert np.allclose(T @ inv_T(T), np.eye(4))


def test_quaternion_yaw_roundtrip():
    for yaw in (-3.0, -1.0, 0.0, 2.5):
        assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw)


def test_upright_face_is_right_handed_and_upright():
    R = upright_face_rotation(-math.pi / 2)     # a face on the +y wall looking into the arena
    assert np.allclose(R[:, 2], [0, -1, 0]) and np.allclose(R[:, 1], [0, 0, 1])
    assert np.allclose(R[:, 0], [1, 0, 0])      # x along +x of map (SPEC Sec. 2)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_marker_id_allocation():
    assert list(device.marker_id_range(1)) == list(range(1, 11))
    assert list(device.marker_id_range(3)) == list(range(21, 31))
    assert device.robot_of_marker(21) == (3, 1) and device.robot_of_marker(30) == (3, 10)
    assert device.robot_of_marker(0) is None


def test_face_layout(hardware):
    faces = device.device_faces(2, hardware)
    assert [f.marker_id for f in faces] == list(range(11, 21))
    assert faces[0].normal_yaw == pytest.approx(math.pi)       # face +1 looks backwards
    assert faces[3].normal_yaw == pytest.approx(0.0, abs=1e-12)  # face +4 looks forwards
    assert faces[1].normal_yaw == pytest.approx(-2 * math.pi / 3)  # +2 is 60 deg CCW of +1
    for face in faces:
        centre = face.T_part_face[:3, 3]
        assert math.hypot(centre[0], centre[1]) == pytest.approx(face.apothem_m)
        assert np.allclose(face.T_part_face[:3, 2], [math.cos(face.normal_yaw), math.sin(face.normal_yaw), 0])
    assert faces[6].part == device.CUBE and faces[6].normal_yaw == pytest.approx(math.pi)


def test_camera_looks_along_platform_x(hardware):
    T = device.T_base_camera(math.pi / 2, hardware)    # platform turned to the left
    assert np.allclose(T[:3, 2], [0, 1, 0], atol=1e-12)  # optical z along base +y
    assert np.allclose(T[:3, 1], [0, 0, -1], atol=1e-12)  # optical y down


def test_scenario_loads(scenario):
    assert [r.id for r in scenario.robots] == [1, 2, 3, 4]
    assert scenario.robot(1).moving and not scenario.robot(4).moving
    assert len(scenario.landmarks.items) == 5
    assert scenario.landmarks.by_id(3).x == pytest.approx(2.0)


def test_missing_key_names_it():
    data = config.load_yaml(config.default_paths()["robot"])
    del data["drive"]["wheel_radius_m"]
    with pytest.raises(config.ConfigError, match="wheel_radius_m"):
        config.robot_from_dict(data)


def test_bad_number_rejected():
    data = config.load_yaml(config.default_paths()["scenario"])
    data["duration_s"] = float("nan")
    with pytest.raises(config.ConfigError, match="duration_s"):
        config.scenario_from_dict(data)


def test_robot_names():
    assert config.robot_name(4) == "robot4" and config.robot_id_from_name("/robot12/") == 12
    with pytest.raises(config.ConfigError):
        config.robot_id_from_name("turtle")


def test_marker_offsets_from_robot_yaml_move_only_their_faces():
    d = config.load_yaml(config.default_paths()["robot"])
    nominal = config.robot_from_dict(d)
    d["device"]["marker_offsets"] = {3: [0.002, -0.001, 0.0005, 0.0, 0.0, 0.02]}
    calibrated = config.robot_from_dict(d)
    assert calibrated.marker_offset(3) == (0.002, -0.001, 0.0005, 0.0, 0.0, 0.02)
    assert calibrated.marker_offset(4) is None
    before, after = device.device_faces(1, nominal), device.device_faces(1, calibrated)
    for a, b in zip(before, after):
        if a.marker_id != 3:
            assert np.array_equal(a.T_part_face, b.T_part_face)
    moved = np.linalg.inv(before[2].T_part_face) @ after[2].T_part_face
    assert np.allclose(moved[:3, 3], [0.002, -0.001, 0.0005])
    assert transforms.rpy_of(moved[:3, :3]) == pytest.approx((0.0, 0.0, 0.02))
    d["device"]["marker_offsets"] = {3: [0.0, 1.0]}
    with pytest.raises(config.ConfigError, match="marker_offsets.3"):
        config.robot_from_dict(d)


def test_servo_zero_offset_turns_the_platform_chain():
    """robot.yaml's servo.zero_offset_rad: the platform (camera, cube) turns by reported + zero; the
    hexagon (fixed to the body) does not move; absent = 0; out of range or not a number refused."""
    d = config.load_yaml(config.default_paths()["robot"])
    nominal = config.robot_from_dict(d)
    assert nominal.servo.zero_offset_rad == 0.0
    d["servo"]["zero_offset_rad"] = 0.02
    zeroed = config.robot_from_dict(d)
    assert np.allclose(device.T_base_camera(0.3, zeroed), device.T_base_camera(0.32, nominal))
    faces = zip(device.device_faces(1, nominal), device.device_faces(1, zeroed))
    for a, b in faces:
        ta, tb = device.T_base_face(a, 0.3, nominal), device.T_base_face(b, 0.3, zeroed)
        assert np.allclose(tb, ta) == (a.part == device.HEXAGON)
    del d["servo"]["zero_offset_rad"]
    assert config.robot_from_dict(d).servo.zero_offset_rad == 0.0
    for bad in (0.6, float("nan"), "left"):
        d["servo"]["zero_offset_rad"] = bad
        with pytest.raises(config.ConfigError, match="zero_offset_rad"):
            config.robot_from_dict(d)


def test_rpy_round_trip():
    R = transforms.rot_rpy(0.1, -0.2, 0.3)
    assert transforms.rpy_of(R) == pytest.approx((0.1, -0.2, 0.3))
    assert np.allclose(R @ R.T, np.eye(3))


def test_covariance6_and_pose3_covariance_round_trip_the_planar_block():
    from agv_common.transforms import POSE_INDEX, covariance6, pose3_covariance
    block = np.array([[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]])
    full = covariance6(block, POSE_INDEX, 1e6)
    assert len(full) == 36 and np.allclose(pose3_covariance(full), block)
    assert [full[7 * i] for i in (2, 3, 4)] == [1e6, 1e6, 1e6]


def test_covariance_ellipse_axes_are_n_sigma_extents_along_the_eigenvectors():
    from agv_common.transforms import covariance_ellipse, rot_z
    R = rot_z(0.6)[:2, :2]
    cov = R @ np.diag([0.09, 0.01]) @ R.T             # std 0.3 m along 0.6 rad, 0.1 m across
    major, minor, angle = covariance_ellipse(cov, 2.0)
    assert (major, minor) == pytest.approx((1.2, 0.4))
    assert math.cos(2.0 * (angle - 0.6)) == pytest.approx(1.0)     # the axis, either way along it
