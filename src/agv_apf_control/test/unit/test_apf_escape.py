"""The parts of the way past the APF's local minima beyond the rotational term (issue 15): the
ended leader's posture law and goal release, the walls, the pair's common rotation sense, the
obstacle velocities it needs."""
import dataclasses
import math

import numpy as np
import pytest

from agv_apf_control import random_cases
from agv_apf_control.controller import Controller
from agv_apf_control.obstacles import ObstacleTracker, robot_obstacles
from agv_apf_control.params import ParamError, params_from_dict
from agv_apf_control.potential import Obstacle
from agv_apf_control.simulation import simulate
from agv_apf_control.tracking import posture_law
from agv_apf_control.virtual_robot import VirtualRobot
from agv_common import config
from apf_scenarios import one_robot_scenario, pose

SHORT = [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(0.1, 0.0, 0.0), "v_m_s": 0.05}]


def beyond(params, **overrides):
    return dataclasses.replace(params, avoidance="vortex_yield", approach_rate_per_s=1.0, **overrides)


def test_posture_law_values():
    # goal straight ahead, same heading: drive straight at gamma e, no turn
    v, omega = posture_law(0.2, 0.0, 0.0, 0.0, 0.25, 0.5, 1.0)
    assert v == pytest.approx(0.05) and omega == pytest.approx(0.0)
    # goal to the left (alpha = theta = 90 deg): no forward speed, turn left
    v, omega = posture_law(0.0, 0.1, 0.0, 0.0, 0.25, 0.5, 1.0)
    assert v == pytest.approx(0.0, abs=1e-12) and omega == pytest.approx(0.5 * math.pi / 2)
    # the distance never grows: de/dt = -v cos(alpha) <= 0 for any pose
    rng = np.random.default_rng(3)
    for _ in range(200):
        px, py, th, goal = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi), rng.uniform(-3, 3)
        v, _ = posture_law(px, py, th, goal, 0.25, 0.5, 1.0)
        assert v * (math.cos(th) * px + math.sin(th) * py) >= -1e-12


@pytest.mark.parametrize("offset", (0.1, -0.15))
def test_robot_beside_its_ended_leader_reaches_it(params, offset):
    """A robot started 0.1-0.15 m aside of a 2 s leader: Eq. 61 with v_d = 0 leaves part of the
    lateral error after the leader ends; the posture law removes it."""
    scenario = one_robot_scenario((0.0, offset, 0.0), SHORT, 80.0)
    paper = simulate(scenario, dataclasses.replace(params, avoidance="paper", approach_rate_per_s=0.0))
    ours = simulate(scenario, beyond(params))
    assert paper.final_error(1)[0] > 0.02
    position, heading = ours.final_error(1)
    assert position < 0.02 and heading < 0.1


def test_goal_beside_a_static_robot_is_reached(params):
    """The end pose 0.7 m from a static robot: the paper's field balances |p| against the push and
    stops short; with the release the robot ends on it, never inside r."""
    trajectory = [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(1.5, 0.0, 0.0), "v_m_s": 0.05}]
    scenario = one_robot_scenario((0.0, 0.0, 0.0), trajectory, 80.0, others=[(2, (2.0, 0.5, 0.0))])
    paper = simulate(scenario, dataclasses.replace(params, avoidance="paper", approach_rate_per_s=0.0))
    ours = simulate(scenario, beyond(params))
    assert paper.final_error(1)[0] > 0.02
    assert ours.final_error(1)[0] <= params.posture_hold_m + 0.002      # within the hold radius
    assert ours.min_distance_m() > params.r_m


def walled_scenario(initial_pose, trajectory, duration_s, others):
    d = {"scenario": "walls", "duration_s": duration_s, "start_time_s": 0.0,
         "arena": {"x_min": 0.0, "x_max": 4.0, "y_min": 0.0, "y_max": 3.0, "wall_y": 3.0},
         "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
         "robots": [{"id": 1, "moving": True, "initial_pose": pose(*initial_pose), "trajectory": trajectory}]
         + [{"id": i, "moving": False, "initial_pose": pose(*p)} for i, p in others]}
    return config.scenario_from_dict(d)


def test_static_robot_near_a_wall_is_passed_on_the_open_side(params):
    """A static robot 0.62 m from the lower wall, 0.28 m below a path: passing on the right (the
    preferred side) would need r + 0.25 m = 0.70 m to the wall; the robot passes on the left,
    reaches its goal and never comes within the body radius of the wall."""
    trajectory = [{"type": "line", "start": pose(0.5, 0.9, 0.0), "end": pose(3.5, 0.9, 0.0), "v_m_s": 0.06}]
    scenario = walled_scenario((0.5, 0.9, 0.0), trajectory, 90.0, [(2, (2.0, 0.62, 0.0))])
    result = simulate(scenario, beyond(params))
    q = result.poses[1]
    assert q[:, 1].min() > 0.2 and result.min_distance_m() > params.r_m
    passing = np.argmin(np.abs(q[:, 0] - 2.0))
    assert q[passing, 1] > 0.62                                    # above the static robot
    assert result.final_error(1)[0] < 0.05


def test_wall_limits_the_approach_and_the_push(params):
    p = beyond(params)
    walls = config.scenario_from_dict({
        "scenario": "w", "duration_s": 1.0, "start_time_s": 0.0,
        "arena": {"x_min": 0.0, "x_max": 4.0, "y_min": 0.0, "y_max": 3.0, "wall_y": 3.0},
        "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
        "robots": [{"id": 1, "moving": True, "initial_pose": pose(1.0, 0.3, -math.pi / 2),
                    "trajectory": [{"type": "line", "start": pose(1.0, 0.3, -math.pi / 2),
                                    "end": pose(1.0, -1.0, -math.pi / 2), "v_m_s": 0.2}]}]}).arena
    controller = Controller(p, VirtualRobot([config.Segment("line", (1.0, 0.3, -math.pi / 2), (1.0, -1.0, -math.pi / 2),
                                                            0.2, 0.0, 0.0)]), arena=walls)
    out = controller.step((1.0, 0.3, -math.pi / 2), 2.0)        # leader 0.4 m on, beyond the wall
    assert out.v_m_s <= p.approach_rate_per_s * (0.3 - p.wall_clearance_m) + 1e-9
    # a push straight into the wall at its clearance is removed, one along it is kept
    push = controller._off_walls((1.0, p.wall_clearance_m, 0.0), 0.1, -0.2, controller._wall_obstacles(
        (1.0, p.wall_clearance_m, 0.0)))
    assert push == pytest.approx((0.1, 0.0))


def test_pair_sense_is_common_and_follows_the_relative_motion(params):
    """Two robots driving past each other 0.3 m apart (the arcs scenario's end): both compute
    clockwise (each keeps the other on its right, no crossing over); head-on: both counter-clockwise."""
    p = beyond(params)

    def sense(own, own_v, other, other_v, current=1):
        c = Controller(p, VirtualRobot(one_robot_scenario((0.0, 0.0, 0.0), SHORT, 10.0).robot(1).trajectory))
        c._last_v = own_v
        return c._pair_sense(own, Obstacle(9, other[0], other[1], 0.45, 1.0,
                                           other_v * math.cos(other[2]), other_v * math.sin(other[2])), current)

    a, b = (2.0, 1.0, math.pi / 2), (2.3, 1.8, -math.pi / 2)
    assert sense(a, 0.06, b, 0.06) == -1 and sense(b, 0.06, a, 0.06) == -1
    a, b = (1.0, 1.5, 0.0), (2.0, 1.5, math.pi)
    assert sense(a, 0.06, b, 0.06) == 1 and sense(b, 0.06, a, 0.06) == 1
    assert sense(a, 0.06, b, 0.06, current=-1) == -1            # inside the hysteresis: kept
    assert sense(a, 0.0, b, 0.0, current=-1) == -1              # no relative motion: kept


def test_arcs_like_pair_passes_without_a_stall(params):
    robots = [{"id": 1, "moving": True, "initial_pose": pose(2.0, 0.3, math.pi / 2),
               "trajectory": [{"type": "line", "start": pose(2.0, 0.3, math.pi / 2), "end": pose(2.0, 2.7, math.pi / 2),
                               "v_m_s": 0.06}]},
              {"id": 2, "moving": True, "initial_pose": pose(2.3, 2.7, -math.pi / 2),
               "trajectory": [{"type": "line", "start": pose(2.3, 2.7, -math.pi / 2),
                               "end": pose(2.3, 0.3, -math.pi / 2), "v_m_s": 0.06}]}]
    scenario = config.scenario_from_dict({
        "scenario": "offset_pass", "duration_s": 70.0, "start_time_s": 0.0,
        "arena": {"x_min": -5.0, "x_max": 9.0, "y_min": -5.0, "y_max": 8.0, "wall_y": 8.0},
        "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
        "robots": robots})
    result = simulate(scenario, beyond(params))
    assert result.min_distance_m() > params.r_m
    a, b = result.poses[1], result.poses[2]
    crossing = np.argmin(np.abs(a[:, 1] - b[:, 1]))
    assert a[crossing, 0] < b[crossing, 0]                      # robot 2 stayed on robot 1's right
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.02


def test_obstacle_tracker_velocity_from_reports():
    tracker = ObstacleTracker(1, (1, 2, 3), "network", 6.0)
    for k in range(30):
        tracker.update("network", 2, 0.1 * 0.05 * k, 1.0, 0.05 * k)      # 0.1 m/s along x
    tracker.update("network", 3, 2.0, 2.0, 1.0)
    v = tracker.velocities(1.45)
    assert v[2] == pytest.approx((0.1, 0.0)) and v[3] == (0.0, 0.0)
    obstacles = robot_obstacles(tracker.reports(1.45), 0.45, 1.0, velocities=v, static_ids=(3,))
    assert (obstacles[0].vx_m_s, obstacles[1].vx_m_s) == (pytest.approx(0.1), 0.0)


def test_random_case_outcome_names_its_failures(params):
    case = random_cases.generate(1, 0)
    outcome = random_cases.run(case, dataclasses.replace(params, avoidance="paper", approach_rate_per_s=0.0),
                               body_radius_m=10.0)      # every robot "touches" a wall 10 m away
    assert not outcome.success and "wall" in outcome.failures


def test_wall_parameters_validated(control_dict, hardware):
    with pytest.raises(ParamError, match="wall_range_m"):
        params_from_dict(dict(control_dict, wall_range_m=0.2, wall_clearance_m=0.25), hardware)
    with pytest.raises(ParamError, match="posture_hold_m"):
        params_from_dict(dict(control_dict, posture_hold_m=0.0), hardware)


def test_yielding_leader_starts_on_the_common_clock(params):
    """A node whose first step comes long after the start (started late, respawned) finds its
    yielding leader where the unyielded one is (here: ended), not at the start pose."""
    trajectory = one_robot_scenario((0.0, 0.0, 0.0), SHORT, 10.0).robot(1).trajectory
    controller = Controller(beyond(params), VirtualRobot(trajectory))
    out = controller.step((0.0, 0.0, 0.0), 1000.0)
    assert out.reference.pose[:2] == pytest.approx((0.1, 0.0)) and out.reference.v_m_s == 0.0
