"""cmd_vel screening: NaN, infinite and absurdly large commands are rejected and counted; real
(even saturating) commands are clamped to the drive's limits; only the robot's own control node
is obeyed on cmd_vel, and the operator's cmd_vel_override has priority (agv_sim.command, issue 20)."""
import threading

import pytest

from agv_common import plausibility
from agv_sim import command
from agv_sim.command import CommandMux, resolve_sources
from agv_sim.hardware import SimRobot, cmd_vel_problem
from agv_sim.params import SimParams, sim_params_from_dict


def mux(hw, scenario, sources=("/robot1/control",)):
    return CommandMux(sources, plausibility.bounds_from(hw, scenario), hw.drive, 10.0, 0.5)


def test_a_second_cmd_vel_publisher_is_refused_and_counted(hw, scenario):
    """Issue 20: a second publisher at 3.9 m/s, 30 rad/s (under the 10x reject factor) drove robot 1 into a wall."""
    m = mux(hw, scenario)
    d = m.decide(command.CONTROL, "/intruder", 3.9, 30.0, 0.0)
    assert not d.apply and d.reason == command.WRONG_SOURCE and "/intruder" in d.detail
    d = m.decide(command.CONTROL, None, 0.1, 0.0, 0.0)      # no caller id at all
    assert not d.apply and d.reason == command.WRONG_SOURCE
    d = m.decide(command.CONTROL, "/robot1/control", 0.1, 0.2, 0.0)
    assert d.apply and (d.v_m_s, d.omega_rad_s) == (0.1, 0.2) and d.reason is None
    assert resolve_sources(SimParams().hardware.cmd_sources, "/robot1/") == ("/robot1/control",)
    assert resolve_sources(("/lab/teleop", "control"), "/robot2") == ("/lab/teleop", "/robot2/control")


def test_commands_are_clamped_to_the_drive_limits_not_ten_times_them(hw, scenario):
    m = mux(hw, scenario)
    d = m.decide(command.CONTROL, "/robot1/control", 3.9, 30.0, 0.0)
    assert d.apply and d.reason == command.CLAMPED
    assert (d.v_m_s, d.omega_rad_s) == (hw.drive.max_v_m_s, hw.drive.max_omega_rad_s)
    d = m.decide(command.CONTROL, "/robot1/control", 1e30, 0.0, 0.0)
    assert not d.apply and d.reason == command.MALFORMED


def test_operator_override_has_priority_while_it_lasts(hw, scenario):
    m = mux(hw, scenario)
    assert m.decide(command.OVERRIDE, "/operator", 0.0, 0.0, 10.0).apply          # any caller: the operator
    d = m.decide(command.CONTROL, "/robot1/control", 0.2, 0.0, 10.3)
    assert not d.apply and d.reason == command.OVERRIDDEN
    assert m.decide(command.OVERRIDE, "/operator", 1.0, 0.0, 10.4).v_m_s == hw.drive.max_v_m_s   # clamped too
    assert not m.decide(command.CONTROL, "/robot1/control", 0.2, 0.0, 10.8).apply
    d = m.decide(command.CONTROL, "/robot1/control", 0.2, 0.0, 11.0)                 # 0.6 s after the last one
    assert d.apply and d.v_m_s == 0.2


def test_commands_are_ramped_to_the_drive_acceleration_limit(hw, scenario):
    """A step from rest to full speed in one control period (20 Hz) would need 5 m/s^2; the drive's
    wheels do robot.yaml's max_wheel_accel_m_s2: each command moves each wheel by at most that x dt."""
    m = mux(hw, scenario)
    a, half, dt = hw.drive.max_wheel_accel_m_s2, 0.5 * hw.drive.wheel_separation_m, 0.05
    d = m.decide(command.CONTROL, "/robot1/control", 0.0, 0.0, 0.0, drive_time_s=10.0)
    assert d.apply and d.reason is None
    v, w, t, ramped = 0.0, 0.0, 10.0, 0
    for _ in range(20):
        t += dt
        d = m.decide(command.CONTROL, "/robot1/control", 0.25, 1.0, 0.0, drive_time_s=t)
        dv, dw = d.v_m_s - v, d.omega_rad_s - w
        wheel_change = max(abs(dv - dw * half), abs(dv + dw * half))
        assert wheel_change <= a * dt + 1e-12
        assert d.omega_rad_s * 0.25 == pytest.approx(d.v_m_s * 1.0)   # the curvature is kept while ramping
        ramped += d.reason == command.ACCEL_LIMITED
        v, w = d.v_m_s, d.omega_rad_s
    assert ramped >= 3 and (v, w) == pytest.approx((0.25, 1.0))        # reached, then no longer ramped
    assert d.reason is None
    # a command after a long pause is not ramped from the old one (the drive had the time to get there)
    d = m.decide(command.CONTROL, "/robot1/control", -0.25, 0.0, 0.0, drive_time_s=t + 5.0)
    assert d.apply and d.reason is None


def test_cmd_sources_parameter():
    assert sim_params_from_dict({"hardware": {"cmd_sources": []}}).hardware.cmd_sources == ()
    assert sim_params_from_dict({"hardware": {"cmd_sources": ["control", "/teleop"]}}).hardware.cmd_sources == (
        "control", "/teleop")


def test_commands_beyond_ten_times_the_wheels_reach_are_malformed(hw):
    d = hw.drive                                   # robot.yaml: 0.40 m/s wheels, 0.24 m apart
    v_max, omega_max = 10.0 * d.max_wheel_speed_m_s, 10.0 * 2.0 * d.max_wheel_speed_m_s / d.wheel_separation_m
    assert (v_max, omega_max) == pytest.approx((4.0, 33.333333))
    for v, w in ((0.2, 1.0), (-0.25, -1.5), (1.0, 5.0), (v_max, -omega_max), (0.0, 0.0)):
        assert cmd_vel_problem(v, w, d, 10.0) is None, (v, w)
    for v, w in ((1e30, 0.0), (0.0, -1e30), (v_max * 1.001, 0.0), (0.0, omega_max * 1.001), (-1e308, 1e308)):
        assert "beyond" in cmd_vel_problem(v, w, d, 10.0), (v, w)
    for v, w in ((float("nan"), 0.0), (0.0, float("inf")), (float("-inf"), float("nan"))):
        assert "non-finite" in cmd_vel_problem(v, w, d, 10.0), (v, w)


def test_a_saturating_command_is_clipped_by_the_drive(hw, scenario):
    robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    assert robot.cmd_problem(2.0, 0.0) is None      # 5x the wheel limit: a real, saturating command
    for k in range(1, 21):                          # re-sent at 10 Hz (the drive's watchdog is 0.5 s)
        robot.set_cmd(2.0, 0.0)
        robot.advance_to(0.1 * k)
    assert 0.9 * hw.drive.max_wheel_speed_m_s < robot.drive.v_m_s <= hw.drive.max_wheel_speed_m_s * 1.05


def test_hardware_node_rejects_and_counts_huge_cmd_vel(hw, scenario):
    pytest.importorskip("rospy")
    ros_node = pytest.importorskip("agv_sim.ros_node")
    from geometry_msgs.msg import Twist

    node = object.__new__(ros_node.HardwareNode)
    node.hardware, node.lock, node.rejections = hw, threading.Lock(), ros_node.Rejections()
    node.health, node.clock = ros_node.diagnostics.NodeHealth(lambda: 0.0), lambda: 0.0
    node.robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    node.name, node.mux = "robot1", mux(hw, scenario, sources=())
    good = Twist()
    good.linear.x, good.angular.z = 0.1, 0.5
    node.on_cmd_vel(good)
    for v, w in ((1e30, 0.0), (0.0, -1e30), (float("nan"), 0.0)):
        bad = Twist()
        bad.linear.x, bad.angular.z = v, w
        node.on_cmd_vel(bad)
    assert node.rejections.counts == {"cmd_vel/malformed": 3}
    assert node.robot.drive.cmd == (0.1, 0.5)         # the last good command holds
