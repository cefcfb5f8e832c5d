"""Reaching the leader once the encounter is over (issue 15 item 3): a robot pushed past its ended
leader's end pose comes back within the suite's settling time; an unseen robot's growing
uncertainty bounds the approach but does not drive a robot off its goal; a leader that yielded
catches up with the common clock."""
import dataclasses
import math

import numpy as np
import pytest

from agv_apf_control.controller import Controller, approach_limited, yield_rate
from agv_apf_control.obstacles import tracked_obstacles
from agv_apf_control.potential import Obstacle
from agv_apf_control.robot_tracker import TargetEstimate
from agv_apf_control.simulation import simulate
from agv_apf_control.virtual_robot import VirtualRobot, unicycle_motion
from apf_scenarios import one_robot_scenario, pose

SHORT = [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(0.1, 0.0, 0.0), "v_m_s": 0.05}]


def beyond(params, **overrides):
    return dataclasses.replace(params, avoidance="vortex_yield", approach_rate_per_s=1.0, **overrides)


def first_time_within(result, robot_id, radius_m):
    """First time (s) from which the robot stays within ``radius_m`` of its virtual robot, or inf."""
    err = np.hypot(*(result.virtual[robot_id][:, :2] - result.poses[robot_id][:, :2]).T)
    outside = np.flatnonzero(err > radius_m)
    if not len(outside):
        return 0.0
    return math.inf if outside[-1] == len(err) - 1 else float(result.t_s[outside[-1] + 1])


@pytest.mark.parametrize("past_m", (0.3, 0.45))
def test_robot_past_its_ended_leader_comes_back_in_time(params, past_m):
    """The end pose 0.7 m from a static robot behind it, the robot ``past_m`` beyond the end pose
    (pushed there during the encounter, as robot 2 of crossing_45_static was): the suite leaves
    about 10 s after the leader ends. Measured 3.2 / 3.7 s from the leader's end to within 5 cm;
    the previous law (posture gain k1 = 0.25 1/s, repulsion faded linearly near the goal) needed
    7.7 / 8.9 s, the residual push taking a share g / goal_release_m of the pull at any distance."""
    scenario = one_robot_scenario((0.1 + past_m, 0.0, 0.0), SHORT, 12.0, others=[(2, (-0.55, 0.3, 0.0))])
    result = simulate(scenario, beyond(params), delay_steps=2, lag_s=0.2)
    assert first_time_within(result, 1, 0.05) < 2.0 + 6.5          # the leader ends at 2 s
    assert result.final_error(1)[0] < 0.03
    assert result.min_distance_m() > params.r_m


def target(x_m, y_m, margin_m):
    return TargetEstimate(2, x_m, y_m, 0.0, 0.0, np.eye(2) * (margin_m / 2.0) ** 2, 2.0, False, margin_m)


def test_uncertainty_margin_stops_the_approach_but_drives_no_one_out(params):
    """A robot 0.9 m from an unseen robot whose r has grown to 1.15 m: it may not approach (v cos(phi)
    <= 0) but is not driven out (that is kept for the nominal r, where the bodies are close)."""
    grown = tracked_obstacles({2: target(1.0, 0.0, 0.7)}, params.r_m, params.R_m)[0]
    assert grown.r_m == pytest.approx(params.r_m + 0.7) and grown.margin_m == pytest.approx(0.7)
    field = grown.for_field()             # the field: nominal r, R with the margin
    assert field.r_m == pytest.approx(params.r_m) and field.R_m == pytest.approx(params.R_m + 0.7)
    assert approach_limited((0.1, 0.0, 0.0), 0.2, [grown], 1.0) == pytest.approx(0.0, abs=1e-12)
    assert approach_limited((0.1, 0.0, math.pi), 0.2, [grown], 1.0) == 0.2          # driving away: free
    assert approach_limited((0.1, 0.0, 0.0), -0.05, [grown], 1.0) == -0.05          # no forced retreat
    # inside the nominal r: driven out as before, at rate x (l - r - 1 mm)
    assert approach_limited((0.6, 0.0, 0.0), 0.1, [grown], 1.0) == pytest.approx(0.4 - 0.45 - 0.001)
    # a robot seen now (margin 0) is unchanged
    seen = Obstacle(2, 1.0, 0.0, 0.45, 1.0)
    assert approach_limited((0.65, 0.0, 0.0), 0.1, [seen], 1.0) == pytest.approx(-0.101)


def test_robot_on_its_goal_does_not_flee_an_unseen_robot(params):
    """The leader has ended, the robot is on its end pose; another robot stands 0.9 m away, unseen
    for a while, its uncertainty margin growing from 0 to 0.7 m (r 1.15 m): the robot stays on its
    goal (before: the saturated push inside the grown r drove it off at full speed, 0.7 m in 3 s,
    robot 2 of crossing_45_static in the whole stack) and never comes closer to the other."""
    p = beyond(params)
    controller = Controller(p, VirtualRobot(one_robot_scenario((0, 0, 0), SHORT, 1.0).robot(1).trajectory))
    robot = (0.1, 0.0, 0.0)
    other = (0.1 + 0.9 * math.cos(1.0), 0.9 * math.sin(1.0))
    dt = 1.0 / p.rate_hz
    closest = math.inf
    for k in range(int(6.0 * p.rate_hz)):
        t = 3.0 + k * dt
        margin = min(0.7, 0.7 * k * dt / 3.0)
        out = controller.step(robot, t, tracked_obstacles({2: target(other[0], other[1], margin)}, p.r_m, p.R_m))
        robot = unicycle_motion(robot, out.v_m_s, out.omega_rad_s, dt)
        closest = min(closest, math.hypot(robot[0] - other[0], robot[1] - other[1]))
        assert math.hypot(robot[0] - 0.1, robot[1]) < 0.05
    assert closest > 0.9 - 0.01


def test_yielded_leader_catches_up_with_the_common_clock(params):
    """Held back 10 s at the start the leader yields (its clock at 0.2); once the robot is on it again
    its clock runs up to yield_max_rate until it is back on the common clock, never past it."""
    assert yield_rate(0.0, params, late=True) == pytest.approx(params.yield_max_rate)
    assert yield_rate(0.0, params, late=False) == 1.0
    assert yield_rate(-0.3, params, late=True) == pytest.approx(params.yield_max_rate)       # robot ahead
    assert yield_rate(params.yield_start_m, params, late=True) == pytest.approx(1.0)
    assert yield_rate(params.yield_full_m, params, late=True) == pytest.approx(params.yield_min_rate)
    p = beyond(params)
    line = [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(3.0, 0.0, 0.0), "v_m_s": 0.05}]
    controller = Controller(p, VirtualRobot(one_robot_scenario((0, 0, 0), line, 1.0).robot(1).trajectory))
    dt = 1.0 / p.rate_hz
    for k in range(int(10.0 * p.rate_hz)):                       # robot stuck at the start pose
        controller.step((0.0, 0.0, 0.0), k * dt)
    late_s = 10.0 - controller._leader_s
    assert late_s > 2.5
    robot = controller._last_reference.pose
    caught_s = None
    for k in range(int(10.0 * p.rate_hz), int(40.0 * p.rate_hz)):  # robot on its leader from now on
        t = k * dt
        out = controller.step(robot, t)
        robot = out.reference.pose
        assert controller._leader_s <= t + 1e-9
        assert abs(out.reference.v_m_s) <= p.max_v_m_s + 1e-12
        if caught_s is None and controller._leader_s >= t - 1e-9:
            caught_s = t
    # at rate 2 the late seconds are made up in as many seconds (plus the ramp from rate 1)
    assert caught_s is not None and caught_s - 10.0 < late_s + 2.0


def test_a_forgotten_robot_inside_R_still_bounds_the_approach(params):
    """The tracker forgets a robot unseen for obstacle_memory_s; if it was inside R its last obstacle
    (grown r) keeps bounding the approach for another obstacle_memory_s: a robot pushed towards it
    (here: its leader straight behind the forgotten one) does not drive into it."""
    p = beyond(params)
    line = [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(3.0, 0.0, 0.0), "v_m_s": 0.05}]
    controller = Controller(p, VirtualRobot(one_robot_scenario((0, 0, 0), line, 1.0).robot(1).trajectory))
    near = tracked_obstacles({2: target(0.6, 0.0, 0.3)}, p.r_m, p.R_m)
    controller.step((0.0, 0.0, 0.0), 20.0, near)               # inside its R (0.6 < 1.3)
    out = controller.step((0.0, 0.0, 0.0), 20.05, [])          # forgotten: no obstacle reported
    assert out.v_m_s <= 1e-12                                  # 0.6 m < grown r 0.75 m: no approach
    out = controller.step((0.0, 0.0, 0.0), 20.05 + p.obstacle_memory_s + 0.1, [])
    assert out.v_m_s > 0.0                                     # after another memory span: free again
