"""agv_common.platform_joint: theta_p from a platform/joint_states message's lists."""
import math

from agv_common import platform_joint


def test_angle_by_joint_name():
    assert platform_joint.angle_from(["platform_joint"], [0.25]) == 0.25
    assert platform_joint.angle_from(["x", "platform_joint"], [9.0, -0.5]) == -0.5


def test_bad_joint_states_give_reasons():
    assert "no joint" in platform_joint.angle_from(["left_wheel_joint"], [1.0])
    assert "no position" in platform_joint.angle_from(["platform_joint"], [])
    assert "non-finite" in platform_joint.angle_from(["platform_joint"], [math.nan])
