"""Seeded random scenarios for the avoidance benchmark (issue 15; kinematic model only, no ROS).

Case ``index`` of seed ``seed`` is drawn from ``numpy.random.default_rng([seed, index])`` alone, so
every case is reproducible on its own. A case has 2-6 moving robots with straight leaders from a
random start to a random goal (1.5-4 m, leader speed 0.03-0.10 m/s, initial heading within
0.3 rad of the path) in a 5 x 4 m area, and 0-4 static robots placed on or beside the straight
paths (0.3-0.7 of the way along, up to 0.35 m to either side: closer than r = 0.45 m, so each
is in some path's way). The area's edges are the arena's walls (the controllers know them, as the
map; a robot whose centre comes closer than its body radius to one has touched it). Starts, goals
and static robots keep ``SPACING_M`` from each other, so no goal lies inside another robot's
activation region R, and static robots ``STATIC_SPACING_M``.
Distances in m, times in s.
"""
import math
from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np

from agv_apf_control.simulation import simulate
from agv_common import config

AREA_M = (5.0, 4.0)           # x, y extent of starts, goals and statics (margin 0.3 m inside), m
SPACING_M = 1.0               # least distance between any two of starts, goals, static robots (= R), m
STATIC_SPACING_M = 1.5        # least distance between two static robots (a gap of 1.5 - 2 r = 0.6 m for the
                              # centre line: passable both ways; narrow passages are unit-tested), m
PATH_M = (1.5, 4.0)           # straight path length range, m
SPEED_M_S = (0.03, 0.10)      # leader speed range, m/s
HEADING_NOISE_RAD = 0.3       # initial heading within this of the path direction, rad
STATIC_ALONG = (0.3, 0.7)     # static robot's place along its path, fraction
STATIC_ASIDE_M = 0.35         # ... and up to this far to either side of it, m
SLACK_FACTOR, SLACK_S = 2.0, 30.0   # time limit = SLACK_FACTOR * longest straight time + SLACK_S, s
_TRIES = 200


@dataclass(frozen=True)
class Case:
    """One generated case: the scenario, each moving robot's goal and straight-path time."""
    scenario: config.Scenario
    goals: Dict[int, np.ndarray]          # robot id -> (x_m, y_m)
    straight_s: Dict[int, float]          # robot id -> path length / leader speed, s


@dataclass(frozen=True)
class Outcome:
    """A case run: success, smallest centre distance of any pair (m), smallest distance of a moving
    robot's centre to a wall (m), time to goal / straight time, and what failed."""
    success: bool
    min_distance_m: float
    min_wall_distance_m: float
    time_ratios: Dict[int, float]         # robot id -> arrival time / straight_s (inf: never arrived)
    failures: Tuple[str, ...] = ()        # of "pair" (< r), "wall" (< body radius), "goal" (a robot not arrived)


def _point(rng):
    return np.array([rng.uniform(0.3, AREA_M[0] - 0.3), rng.uniform(0.3, AREA_M[1] - 0.3)])


def _clear(p, taken):
    return all(np.hypot(*(p - q)) >= SPACING_M for q in taken)


def _pose(xy, theta):
    return {"x": float(xy[0]), "y": float(xy[1]), "theta": float(theta)}


def _moving_robots(rng, n, taken):
    robots = []
    while len(robots) < n:
        start = _point(rng)
        if not _clear(start, taken):
            continue
        for _ in range(_TRIES):
            goal = _point(rng)
            if PATH_M[0] <= np.hypot(*(goal - start)) <= PATH_M[1] and _clear(goal, taken + [start]):
                break
        else:
            continue
        taken += [start, goal]
        robots.append((start, goal, rng.uniform(*SPEED_M_S)))
    return robots


def _static_robots(rng, n, paths, taken):
    statics = []
    for _ in range(_TRIES):
        if len(statics) == n:
            break
        start, goal, _ = paths[rng.integers(len(paths))]
        direction = (goal - start) / np.hypot(*(goal - start))
        xy = (start + rng.uniform(*STATIC_ALONG) * (goal - start)
              + rng.uniform(-STATIC_ASIDE_M, STATIC_ASIDE_M) * np.array([-direction[1], direction[0]]))
        if _clear(xy, taken) and all(np.hypot(*(xy - q)) >= STATIC_SPACING_M for q in statics):
            taken.append(xy)
            statics.append(xy)
    return statics


def generate(seed, index):
    """Case ``index`` of the benchmark with seed ``seed`` (a ``Case``)."""
    rng = np.random.default_rng([seed, index])
    taken = []
    paths = _moving_robots(rng, int(rng.integers(2, 7)), taken)
    statics = _static_robots(rng, int(rng.integers(0, 5)), paths, taken)
    robots, goals, straight = [], {}, {}
    for robot_id, (start, goal, speed) in enumerate(paths, 1):
        theta = math.atan2(goal[1] - start[1], goal[0] - start[0])
        line = {"type": "line", "start": _pose(start, theta), "end": _pose(goal, theta), "v_m_s": float(speed)}
        robots.append({"id": robot_id, "moving": True, "trajectory": [line],
                       "initial_pose": _pose(start, theta + rng.uniform(-HEADING_NOISE_RAD, HEADING_NOISE_RAD))})
        goals[robot_id] = goal
        straight[robot_id] = float(np.hypot(*(goal - start)) / speed)
    for k, xy in enumerate(statics):
        robots.append({"id": len(paths) + 1 + k, "moving": False, "initial_pose": _pose(xy, 0.0)})
    limit = SLACK_FACTOR * max(straight.values()) + SLACK_S      # the time limit
    scenario = config.scenario_from_dict({
        "scenario": "random_%d_%d" % (seed, index), "duration_s": limit, "start_time_s": 0.0,
        "arena": {"x_min": 0.0, "x_max": AREA_M[0], "y_min": 0.0, "y_max": AREA_M[1], "wall_y": AREA_M[1]},
        "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
        "robots": robots})
    return Case(scenario, goals, straight)


def run(case, params, goal_tolerance_m=0.05, body_radius_m=0.20):
    """Run ``case`` in the kinematic model (``simulation.simulate``) with ``params``.

    A robot arrives when its leader has finished and it is within ``goal_tolerance_m`` of its goal;
    the run stops once every robot has arrived, or at the time limit (the scenario's duration).
    Success: every robot arrived, no pair of robots (moving or static) came closer than r and no
    moving robot's centre closer than ``body_radius_m`` (robot.yaml body.radius_m) to a wall.
    """
    arrival: Dict[int, float] = {}

    def all_arrived(t_s, poses):
        for robot_id, pose in poses.items():
            if (robot_id not in arrival and t_s >= case.straight_s[robot_id]
                    and math.hypot(pose[0] - case.goals[robot_id][0], pose[1] - case.goals[robot_id][1])
                    <= goal_tolerance_m):
                arrival[robot_id] = t_s
        return len(arrival) == len(poses)

    result = simulate(case.scenario, params, stop_when=all_arrived)
    ratios = {i: arrival.get(i, math.inf) / t for i, t in case.straight_s.items()}
    d = result.min_distance_m()
    a = case.scenario.arena
    wall = min(float(min(q[:, 0].min() - a.x_min, a.x_max - q[:, 0].max(), q[:, 1].min() - a.y_min,
                         a.y_max - q[:, 1].max())) for q in result.poses.values())
    failures = tuple(name for name, failed in (("pair", d < params.r_m), ("wall", wall < body_radius_m),
                                               ("goal", len(arrival) < len(case.goals))) if failed)
    return Outcome(not failures, d, wall, ratios, failures)
