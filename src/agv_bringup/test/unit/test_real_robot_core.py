"""ROS-free cores of the real-robot tools: readiness of the team (start tool), base adapter, the nodes' schemas."""
import math
import os

import pytest

from agv_bringup import base_adapter, params, readiness
from agv_common import config
from agv_common.schema import ParamError

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")

PARAMS = readiness.ReadinessParams(max_age_s=1.0, max_position_std_m=0.05, max_yaw_std_rad=0.05)


def _cov(sx, sy, syaw):
    c = [0.0] * 36
    c[0], c[7], c[35] = sx * sx, sy * sy, syaw * syaw
    return c


def test_pose_std_reads_x_y_yaw_and_flags_bad_covariances():
    assert readiness.pose_std(_cov(0.01, 0.02, 0.03)) == pytest.approx((0.01, 0.02, 0.03))
    assert all(math.isnan(v) for v in readiness.pose_std([0.0] * 9))
    bad = _cov(0.01, 0.02, 0.03)
    bad[7] = -1.0
    assert math.isnan(readiness.pose_std(bad)[1])


def test_a_robot_is_ready_only_when_alive_and_localized():
    good = (10.0, (0.01, 0.01, 0.01))
    assert readiness.robot_problem(good, 10.5, PARAMS) is None
    assert "no ekf/odom" in readiness.robot_problem(None, 10.5, PARAMS)
    assert "old" in readiness.robot_problem(good, 11.5, PARAMS)
    assert "not localized" in readiness.robot_problem((10.0, (0.01, 0.08, 0.01)), 10.2, PARAMS)
    assert "not localized" in readiness.robot_problem((10.0, (0.01, 0.01, 0.06)), 10.2, PARAMS)
    assert "not valid" in readiness.robot_problem((10.0, (math.nan, 0.01, 0.01)), 10.2, PARAMS)


def test_team_problems_lists_every_robot_not_ready():
    latest = {1: (10.0, (0.01, 0.01, 0.01)), 2: (10.0, (0.2, 0.2, 0.2))}
    assert sorted(readiness.team_problems(latest, [1, 2, 3], 10.1, PARAMS)) == [2, 3]
    assert readiness.team_problems(latest, [1], 10.1, PARAMS) == {}


def _yaml(name):
    return config.load_yaml(os.path.join(CONFIG, name))


@pytest.mark.parametrize("cls, name", [(params.StartParams, "start.yaml"), (params.WatchdogParams, "watchdog.yaml"),
                                       (params.BaseAdapterParams, "base_adapter.yaml")])
def test_each_yaml_is_its_schema_with_the_same_defaults(cls, name):
    assert params.read_params(cls, _yaml(name)) == cls()


@pytest.mark.parametrize("cls, name, key, typo", [
    (params.StartParams, "start.yaml", "max_yaw_std_rad", "max_yaw_std"),
    (params.WatchdogParams, "watchdog.yaml", "timeout_s", "timeout"),
    (params.BaseAdapterParams, "base_adapter.yaml", "max_gap_s", "max_gap")])
def test_a_typo_is_refused_with_the_suggestion(cls, name, key, typo):
    d = _yaml(name)
    d[typo] = d.pop(key)
    with pytest.raises(ParamError, match=r"unknown parameter '~%s' \(did you mean '~%s'\?\)" % (typo, key)):
        params.read_params(cls, d)


@pytest.mark.parametrize("cls, name, key, value", [
    (params.StartParams, "start.yaml", "max_yaw_std_rad", 0.0), (params.StartParams, "start.yaml", "timeout_s", -1),
    (params.WatchdogParams, "watchdog.yaml", "topics", []), (params.WatchdogParams, "watchdog.yaml", "topics", "x"),
    (params.BaseAdapterParams, "base_adapter.yaml", "input", "twist"),
    (params.BaseAdapterParams, "base_adapter.yaml", "left_joint", "")])
def test_bad_values_are_refused_naming_the_key(cls, name, key, value):
    d = _yaml(name)
    d[key] = value
    with pytest.raises(ParamError, match="'~%s'" % key):
        params.read_params(cls, d)
    del d[key]
    with pytest.raises(ParamError, match="missing parameter '~%s'" % key):
        params.read_params(cls, d)


def test_ticks_from_angle_inverts_eq37_and_wraps_like_int32():
    assert base_adapter.ticks_from_angle(2.0 * math.pi, 4096) == 4096
    assert base_adapter.ticks_from_angle(-math.pi, 4096) == -2048
    assert base_adapter.ticks_from_angle(2.0 * math.pi * 2 ** 20, 4096) == base_adapter.wrap_int32(2 ** 32)


def test_twist_integrator_gives_the_wheel_angles_of_a_straight_line_and_a_turn():
    r, sep = 0.035, 0.24
    integ = base_adapter.TwistIntegrator(r, sep, max_gap_s=0.5)
    for k in range(101):                          # 0.1 m/s for 2 s at 50 Hz: 0.2 m per wheel
        assert integ.step(k * 0.02, 0.1, 0.0) is None
    assert integ.left_rad == pytest.approx(0.2 / r) and integ.right_rad == pytest.approx(0.2 / r)
    turn = base_adapter.TwistIntegrator(r, sep, max_gap_s=0.5)
    for k in range(51):                           # on the spot, 1 rad/s for 1 s: wheels +-0.12 m
        turn.step(k * 0.02, 0.0, 1.0)
    assert turn.right_rad == pytest.approx(sep / 2.0 / r) and turn.left_rad == pytest.approx(-sep / 2.0 / r)


def test_twist_integrator_rejects_bad_input_and_does_not_invent_motion_over_a_gap():
    integ = base_adapter.TwistIntegrator(0.035, 0.24, max_gap_s=0.5)
    assert integ.step(0.0, 0.1, 0.0) is None
    assert "non-finite" in integ.step(0.02, math.nan, 0.0)
    assert "not after" in integ.step(0.0, 0.1, 0.0)
    assert integ.step(5.0, 0.1, 0.0) is None      # 5 s of silence: not integrated
    assert integ.left_rad == 0.0


def test_joint_positions_by_name():
    assert base_adapter.joint_positions(["r", "l"], [2.0, 1.0], "l", "r") == (1.0, 2.0)
    assert "without positions" in base_adapter.joint_positions(["l"], [1.0], "l", "r")
    assert "without positions" in base_adapter.joint_positions(["l", "r"], [], "l", "r")
    assert "non-finite" in base_adapter.joint_positions(["l", "r"], [1.0, math.inf], "l", "r")
