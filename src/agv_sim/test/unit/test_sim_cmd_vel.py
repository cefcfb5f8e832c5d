"""cmd_vel screening: NaN, infinite and absurdly large commands are rejected and counted; real
(even saturating) commands go to the drive, which clips them at the wheel speed limit."""
import threading

import pytest

from agv_sim.hardware import SimRobot, cmd_vel_problem
from agv_sim.params import SimParams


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
    node.robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    good = Twist()
    good.linear.x, good.angular.z = 0.1, 0.5
    node.on_cmd_vel(good)
    for v, w in ((1e30, 0.0), (0.0, -1e30), (float("nan"), 0.0)):
        bad = Twist()
        bad.linear.x, bad.angular.z = v, w
        node.on_cmd_vel(bad)
    assert node.rejections.counts == {"cmd_vel": 3}
    assert node.robot.drive.cmd == (0.1, 0.5)         # the last good command holds
