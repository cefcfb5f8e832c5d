"""Closed-loop kinematic runs (unicycle + controller + APF) on small scenarios built in code."""
import math
from dataclasses import replace

import numpy as np
import pytest

from agv_apf_control.simulation import simulate
from apf_scenarios import one_robot_scenario, pose

LINE = {"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(4.0, 0.0, 0.0), "v_m_s": 0.05}


def tracking_errors(result, robot_id=1):
    q, v = result.poses[robot_id], result.virtual[robot_id]
    return np.hypot(v[:, 0] - q[:, 0], v[:, 1] - q[:, 1])


def test_converges_to_straight_leader(params):
    scenario = one_robot_scenario((-0.2, 0.3, -0.5), [LINE], 60.0)
    result = simulate(scenario, params)
    err = tracking_errors(result)
    assert err[0] == pytest.approx(math.hypot(0.2, 0.3))
    t = result.t_s
    assert err[t >= 40.0].max() < 0.01
    position, heading = result.final_error(1)
    assert position < 0.002 and heading < 0.01


def test_converges_to_curved_leader(params):
    # a 1 m radius circle at 0.1 m/s (omega_d = 0.1 rad/s) followed for 3/4 of a turn
    arc = {"type": "arc", "start": pose(0.0, 0.0, 0.0), "v_m_s": 0.1, "omega_rad_s": 0.1, "duration_s": 47.0}
    scenario = one_robot_scenario((0.0, -0.3, 0.4), [arc], 47.0)
    result = simulate(scenario, params)
    err = tracking_errors(result)
    assert err[0] == pytest.approx(0.3)
    assert err[result.t_s >= 30.0].max() < 0.01
    q = result.poses[1][-1]
    assert math.hypot(q[0], q[1] - 1.0) == pytest.approx(1.0, abs=0.01)      # on the circle


def test_static_obstacle_next_to_path_is_avoided_and_path_rejoined(params):
    # obstacle 0.1 m beside the path: the straight path would pass at 0.1 m < r
    obstacle = (1.5, 0.1, params.r_m, params.R_m)
    scenario = one_robot_scenario((0.0, 0.0, 0.0), [LINE], 80.0, static_obstacles=[obstacle])
    result = simulate(scenario, params)
    q = result.poses[1]
    distance = np.hypot(q[:, 0] - obstacle[0], q[:, 1] - obstacle[1])
    assert distance.min() > params.r_m + 0.1                     # measured 0.566 m
    assert np.abs(q[:, 1]).max() > 0.3                           # it really swerved (right side, -y)
    left_region = np.argmax((distance >= params.R_m) & (q[:, 0] > obstacle[0]))
    assert left_region > 0
    err = tracking_errors(result)
    assert err[left_region + 200:].max() < 0.01                  # back on the leader 10 s after leaving R
    assert result.final_error(1)[0] < 0.001


def obstacle_on_path_run(params, avoidance, duration_s):
    """Robot 1 on LINE with a static obstacle exactly on it at x = 1.5 m: (obstacle, result, distances)."""
    params = replace(params, avoidance=avoidance)
    obstacle = (1.5, 0.0, params.r_m, params.R_m)
    result = simulate(one_robot_scenario((0.0, 0.0, 0.0), [LINE], duration_s, static_obstacles=[obstacle]), params)
    q = result.poses[1]
    return obstacle, result, np.hypot(q[:, 0] - obstacle[0], q[:, 1] - obstacle[1])


def test_obstacle_exactly_on_path_stalls_the_paper_field_but_is_never_entered(params):
    # the symmetric case is the APF's local minimum: the robot stops behind the obstacle and, with the
    # virtual robot 2.5 m ahead at the end, is still not pulled into r (max_position_error_m < max_slope_per_m)
    obstacle, result, distance = obstacle_on_path_run(params, "paper", 80.0)
    q = result.poses[1]
    assert distance.min() > params.r_m + 0.05
    assert q[-1, 0] < obstacle[0] - params.r_m                  # stalled in front of it
    assert result.virtual[1][-1][0] - q[-1, 0] > 2.0


@pytest.mark.parametrize("avoidance", ["vortex", "stall", "vortex_yield"])
def test_obstacle_exactly_on_path_is_passed_on_the_right(params, avoidance):
    # the same local minimum with a way out: the robot passes (on its right, -y) and reaches the end
    obstacle, result, distance = obstacle_on_path_run(params, avoidance, 120.0)
    q = result.poses[1]
    assert distance.min() > params.r_m + 0.05
    assert q[np.argmin(np.abs(q[:, 0] - obstacle[0])), 1] < -params.r_m
    assert result.final_error(1)[0] < 0.01


def test_static_robot_is_an_obstacle_with_robot_radii(params):
    scenario = one_robot_scenario((0.0, 0.0, 0.0), [LINE], 80.0, others=[(4, (1.5, -0.15, 0.0))])
    result = simulate(scenario, params)
    assert result.min_distance_m() > params.r_m + 0.1
    assert result.final_error(1)[0] < 0.001


def test_robot_holds_still_before_start(params):
    scenario = one_robot_scenario((0.0, 0.1, 0.2), [LINE], 10.0)
    scenario = scenario.__class__(**{**scenario.__dict__, "start_time_s": 5.0})
    result = simulate(scenario, params)
    before = result.t_s < 5.0
    assert np.all(result.commands[1][before] == 0.0)
    assert np.abs(result.poses[1][before] - result.poses[1][0]).max() < 1e-12
    assert np.any(result.commands[1][~before] != 0.0)
