"""The URDF and config/robot.yaml describe the same robot (one fact, checked in one place)."""
import math
import os

import numpy as np
import pytest

from agv_description.urdf_model import UrdfModel, revolute_limits
from agv_common import config, device

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.join(HERE, "..", "..", "urdf", "agv.urdf")


@pytest.fixture(scope="module")
def model():
    return UrdfModel(URDF)


@pytest.fixture(scope="module")
def hw():
    return config.load_robot(config.default_paths()["robot"])


def test_frames_of_the_contract_exist(model):
    for name in ("base_link", "platform_link", "camera_color_optical_frame"):
        assert name in model.link_names()


@pytest.mark.parametrize("theta_p", [0.0, 1.0, -2.5])
def test_camera_frame_matches_device_geometry(model, hw, theta_p):
    urdf_T = model.T("base_link", "camera_color_optical_frame", {"platform_joint": theta_p})
    assert np.allclose(urdf_T, device.T_base_camera(theta_p, hw), atol=1e-9)


def test_platform_joint_limits_match_servo(model, hw):
    with open(URDF) as f:
        lower, upper = revolute_limits(f.read(), "platform_joint")      # what the joint relay reads
    assert lower == pytest.approx(math.radians(hw.servo.min_angle_deg))
    assert upper == pytest.approx(math.radians(hw.servo.max_angle_deg))
    assert np.allclose(model.joints["platform_joint"]["T"][:3, 3], [*hw.axis_xy_m, hw.platform_z_m])


def test_wheels_match_drive(model, hw):
    left = model.T("base_link", "left_wheel_link")[:3, 3]
    right = model.T("base_link", "right_wheel_link")[:3, 3]
    assert left[1] - right[1] == pytest.approx(hw.drive.wheel_separation_m)
    assert float(model.geometry("left_wheel_link").get("radius")) == pytest.approx(hw.drive.wheel_radius_m)
    assert left[2] == pytest.approx(hw.drive.wheel_radius_m)


def test_body_and_device_parts_match(model, hw):
    body = model.geometry("body_link")
    assert float(body.get("radius")) == pytest.approx(hw.body_radius_m)
    top = model.T("base_link", "body_link")[2, 3] + float(body.get("length")) / 2
    assert top == pytest.approx(hw.body_height_m)
    hexagon = model.geometry("hexagon_link")
    assert float(hexagon.get("radius")) == pytest.approx(hw.hexagon.apothem_m)
    assert float(hexagon.get("length")) == pytest.approx(hw.hexagon.face_height_m)
    assert model.T("base_link", "hexagon_link")[2, 3] == pytest.approx(hw.hexagon.center_z_m)
    cube = model.geometry("cube_link")
    assert [float(v) for v in cube.get("size").split()] == pytest.approx([2 * hw.cube.apothem_m] * 3)
    assert model.T("base_link", "cube_link")[2, 3] == pytest.approx(hw.cube.center_z_m)


@pytest.mark.parametrize("joint", ["no_such_joint", "camera_joint_fixed"])
def test_revolute_limits_of_a_missing_or_fixed_joint_is_an_error(joint):
    text = '<robot name="r"><link name="a"/><link name="b"/><joint name="camera_joint_fixed" type="fixed">' \
           '<parent link="a"/><child link="b"/></joint></robot>'
    with pytest.raises(ValueError, match=joint):
        revolute_limits(text, joint)
