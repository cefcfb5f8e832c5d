"""The virtual leader: straight segment (the paper), arcs, several segments, wait and hold."""
import math

import pytest

from agv_apf_control.virtual_robot import VirtualRobot, unicycle_motion
from agv_common.config import Segment

LINE = Segment("line", (0.5, 1.2, 0.0), (3.5, 1.2, 0.0), 0.05)


def test_straight_segment_like_the_paper():
    vr = VirtualRobot([LINE])
    assert vr.duration_s == pytest.approx(60.0)
    ref = vr.reference(30.0)
    assert ref.pose == pytest.approx((2.0, 1.2, 0.0))
    assert (ref.v_m_s, ref.omega_rad_s) == (0.05, 0.0)


def test_waits_before_start_and_holds_end():
    vr = VirtualRobot([LINE])
    for t in (None, -3.0):
        ref = vr.reference(t)
        assert ref.pose == pytest.approx((0.5, 1.2, 0.0)) and ref.v_m_s == 0.0
    ref = vr.reference(75.0)
    assert ref.pose == pytest.approx((3.5, 1.2, 0.0))
    assert (ref.v_m_s, ref.omega_rad_s) == (0.0, 0.0)


def test_line_heading_is_direction_of_travel():
    vr = VirtualRobot([Segment("line", (3.5, 1.9, 0.0), (0.5, 1.9, 0.0), 0.1)])
    assert vr.reference(10.0).pose == pytest.approx((2.5, 1.9, math.pi))


def test_quarter_arc():
    # radius v/omega = 1 m, a quarter turn from the origin facing +x ends at (1, 1) facing +y
    arc = Segment("arc", (0.0, 0.0, 0.0), None, 0.1, 0.1, math.pi / 2 / 0.1)
    vr = VirtualRobot([arc])
    assert vr.end_pose == pytest.approx((1.0, 1.0, math.pi / 2))
    mid = vr.reference(math.pi / 4 / 0.1)
    assert mid.pose == pytest.approx((math.sqrt(0.5), 1 - math.sqrt(0.5), math.pi / 4))
    assert (mid.v_m_s, mid.omega_rad_s) == (0.1, 0.1)


def test_segments_run_one_after_another():
    arc = Segment("arc", (1.0, 0.0, 0.0), None, 0.1, -0.2, 5.0)
    vr = VirtualRobot([Segment("line", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.1), arc])
    assert vr.duration_s == pytest.approx(15.0)
    assert vr.reference(12.0).pose == pytest.approx(unicycle_motion((1.0, 0.0, 0.0), 0.1, -0.2, 2.0))
    assert vr.reference(12.0).omega_rad_s == -0.2
    assert vr.reference(20.0).pose == pytest.approx(unicycle_motion((1.0, 0.0, 0.0), 0.1, -0.2, 5.0))


def test_unicycle_motion_matches_fine_euler():
    pose = (0.3, -0.2, 2.5)
    for _ in range(10000):
        step = 1e-3 * 0.2
        pose = (pose[0] + step * math.cos(pose[2]), pose[1] + step * math.sin(pose[2]), pose[2] + 1e-3 * 0.7)
    exact = unicycle_motion((0.3, -0.2, 2.5), 0.2, 0.7, 10.0)
    assert exact[:2] == pytest.approx(pose[:2], abs=1e-3)
    assert math.cos(exact[2] - pose[2]) == pytest.approx(1.0)


def test_rejects_empty_and_degenerate():
    with pytest.raises(ValueError):
        VirtualRobot([])
    with pytest.raises(ValueError):
        VirtualRobot([Segment("line", (1.0, 1.0, 0.0), (1.0, 1.0, 0.0), 0.1)])
