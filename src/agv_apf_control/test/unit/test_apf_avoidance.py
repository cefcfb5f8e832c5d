"""Ways out of the APF's local minima (issue 15): rotational term, passing side, approach limit,
leader yielding, and the closed-loop cases of the issue (head-on minimum, a narrow passage)."""
import dataclasses
import math

import numpy as np
import pytest

from agv_apf_control import random_cases
from agv_apf_control.controller import approach_limited, yield_rate
from agv_apf_control.potential import Obstacle, gradient, passing_side, rotational
from agv_apf_control.simulation import simulate
from agv_common import config
from apf_scenarios import one_robot_scenario, pose

MODES = ("vortex", "stall", "vortex_yield")


def test_rotational_term_is_perpendicular_and_scaled():
    o = Obstacle(2, 1.0, 0.0, 0.45, 1.0)
    gx, gy = gradient((0.4, 0.1), o, 1.0, 0.02)
    tx, ty = rotational(gx, gy, 1, 0.7)
    assert tx * gx + ty * gy == pytest.approx(0.0, abs=1e-15)
    assert math.hypot(tx, ty) == pytest.approx(0.7 * math.hypot(gx, gy))
    # Eq. 56 subtracts it: side +1 drives the robot (west of the obstacle, heading east) to -y, its right
    assert -ty < 0.0 and rotational(gx, gy, -1, 0.7) == (-tx, -ty)


def test_passing_side_prefers_the_right():
    ahead = Obstacle(2, 1.0, 0.0, 0.45, 1.0)
    assert passing_side((0.0, 0.0, 0.0), ahead, math.radians(20)) == 1
    slightly_right = Obstacle(2, 1.0, -0.2, 0.45, 1.0)          # 11 deg right: still passed on the right
    assert passing_side((0.0, 0.0, 0.0), slightly_right, math.radians(20)) == 1
    clearly_right = Obstacle(2, 1.0, -0.5, 0.45, 1.0)           # 27 deg right: passed on the left
    assert passing_side((0.0, 0.0, 0.0), clearly_right, math.radians(20)) == -1
    assert passing_side((0.0, 0.0, math.pi), Obstacle(2, -1.0, 0.5, 0.45, 1.0), math.radians(20)) == -1


def test_approach_is_limited_to_rate_times_clearance():
    o = Obstacle(2, 1.0, 0.0, 0.45, 1.0)
    assert approach_limited((0.45, 0.0, 0.0), 0.2, [o], 1.0) == pytest.approx(0.099)     # 0.55 - 0.45 - 1 mm
    assert approach_limited((0.45, 0.0, math.pi), 0.2, [o], 1.0) == 0.2                  # driving away
    assert approach_limited((0.45, 0.0, 0.0), -0.2, [o], 1.0) == -0.2                    # backing off
    assert approach_limited((0.65, 0.0, 0.0), 0.1, [o], 1.0) == pytest.approx(-0.101)     # inside r: out
    assert approach_limited((0.45, 0.0, 0.0), 0.2, [o], 0.0) == 0.2                      # off
    sideways = approach_limited((0.45, 0.0, math.pi / 2), 0.2, [o], 1.0)
    assert sideways == 0.2


def test_yield_rate(params):
    assert yield_rate(0.0, params) == 1.0
    assert yield_rate(params.yield_full_m + 1.0, params) == pytest.approx(params.yield_min_rate)
    middle = 0.5 * (params.yield_start_m + params.yield_full_m)
    assert yield_rate(middle, params) == pytest.approx(0.5 * (1.0 + params.yield_min_rate))


def head_on_scenario(duration_s):
    """Robots 1 and 2 swap places on one straight line: exactly symmetric, the field's minimum."""
    robots = [{"id": 1, "moving": True, "initial_pose": pose(0.0, 0.0, 0.0),
               "trajectory": [{"type": "line", "start": pose(0.0, 0.0, 0.0), "end": pose(3.0, 0.0, 0.0),
                               "v_m_s": 0.05}]},
              {"id": 2, "moving": True, "initial_pose": pose(3.0, 0.0, math.pi),
               "trajectory": [{"type": "line", "start": pose(3.0, 0.0, math.pi), "end": pose(0.0, 0.0, math.pi),
                               "v_m_s": 0.05}]}]
    return config.scenario_from_dict({
        "scenario": "head_on", "duration_s": duration_s, "start_time_s": 0.0,
        "arena": {"x_min": -5.0, "x_max": 5.0, "y_min": -5.0, "y_max": 5.0, "wall_y": 5.0},
        "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
        "robots": robots})


def test_head_on_paper_field_locks_the_pair(params):
    result = simulate(head_on_scenario(120.0), dataclasses.replace(params, avoidance="paper"))
    assert result.min_distance_m() > params.r_m
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] > 1.0           # face to face for good


@pytest.mark.parametrize("avoidance", MODES)
def test_head_on_pair_separates_and_passes(params, avoidance):
    result = simulate(head_on_scenario(120.0), dataclasses.replace(params, avoidance=avoidance))
    assert result.min_distance_m() > params.r_m + 0.05
    a, b = result.poses[1], result.poses[2]
    assert a[-1, 0] > 2.9 and b[-1, 0] < 0.1                   # they swapped sides
    crossing = np.argmin(np.abs(a[:, 0] - b[:, 0]))
    assert a[crossing, 1] < 0.0 < b[crossing, 1]               # each passed on its right
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.05


@pytest.mark.parametrize("avoidance", ("paper",) + MODES)
def test_narrow_passage_is_passed_or_waited_at_never_entered(params, avoidance):
    """Two static robots 2 r + 5 cm apart across the path: the robot may pass or wait, never come
    closer than r to either, and it does not oscillate (its distance has no second approach)."""
    p = dataclasses.replace(params, avoidance=avoidance)
    half_gap = p.r_m + 0.025
    scenario = one_robot_scenario((0.0, 0.0, 0.0), [{"type": "line", "start": pose(0.0, 0.0, 0.0),
                                                     "end": pose(3.0, 0.0, 0.0), "v_m_s": 0.05}], 150.0,
                                  others=[(2, (1.5, half_gap, 0.0)), (3, (1.5, -half_gap, 0.0))])
    result = simulate(scenario, p)
    assert result.min_distance_m() >= p.r_m
    q = result.poses[1]
    passed = q[-1, 0] > 1.5 + p.R_m
    v = result.commands[1][:, 0]
    assert passed or np.abs(v[-200:]).max() < 1e-3             # through, or standing still at the end
    clearance = np.minimum(np.hypot(q[:, 0] - 1.5, q[:, 1] - half_gap), np.hypot(q[:, 0] - 1.5, q[:, 1] + half_gap))
    assert run_ups(clearance) == 0


def run_ups(distance_m, step_m=0.02):
    """How often ``distance_m`` falls by more than ``step_m`` after having risen by more than it."""
    count, low, high, rising = 0, distance_m[0], distance_m[0], False
    for d in distance_m:
        if rising and d < high - step_m:
            count, rising, low = count + 1, False, d
        elif not rising and d > low + step_m:
            rising, high = True, d
        low, high = min(low, d), max(high, d) if rising else d
    return count


def test_random_cases_are_reproducible_and_as_specified():
    a, b, c = random_cases.generate(7, 3), random_cases.generate(7, 3), random_cases.generate(7, 4)
    assert a.scenario == b.scenario and a.straight_s == b.straight_s
    assert a.scenario.robots != c.scenario.robots
    for index in range(30):
        case = random_cases.generate(7, index)
        moving = [s for s in case.scenario.robots if s.moving]
        assert 2 <= len(moving) <= 6 and len(case.scenario.robots) - len(moving) <= 4
        for s in moving:
            line = s.trajectory[0]
            assert random_cases.PATH_M[0] <= math.hypot(line.end[0] - line.start[0], line.end[1] - line.start[1]) \
                <= random_cases.PATH_M[1]
            assert random_cases.SPEED_M_S[0] <= line.v_m_s <= random_cases.SPEED_M_S[1]
