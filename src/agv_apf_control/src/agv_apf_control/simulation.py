"""Closed-loop kinematic simulation of a scenario (tests and bench only; no ROS, no sensors).

Every moving robot integrates the unicycle (Eq. 53) exactly under a zero-order hold of its own
``Controller`` command, at the controller's rate. Static robots of the scenario are obstacles at
their initial poses; the other moving robots are obstacles at their current (true) positions.
``Disturbances`` stand in for the real stack: pose noise and bias (EKF error), command delay and
drive lag (latency), other robots frozen part of the time (the behaviour tree's camera looking at
the landmarks) or withheld in time windows (a WiFi cut). Each robot keeps the other moving robots
in its own ``ObstacleTracker`` (memory ``obstacle_memory_s``, reports aged and grown by the
``stale_growth`` parameters) as the node does; static robots are always current.
"""
import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from agv_apf_control.controller import Controller
from agv_apf_control.obstacles import ObstacleTracker, robot_obstacles, stale_growth, static_obstacles
from agv_apf_control.virtual_robot import VirtualRobot, unicycle_motion
from agv_common.angles import wrap_angle


@dataclass
class SimulationResult:
    """Sampled run: times (s), true poses and virtual poses per moving robot id, shape (N, 3)."""
    t_s: np.ndarray
    poses: Dict[int, np.ndarray]
    virtual: Dict[int, np.ndarray]
    commands: Dict[int, np.ndarray]           # (N, 2): v_m_s, omega_rad_s
    static_xy: Dict[int, np.ndarray] = field(default_factory=dict)

    def min_distance_m(self):
        """Smallest centre distance between any two robots over the run, m."""
        tracks = dict(self.poses)
        for robot_id, xy in self.static_xy.items():
            tracks[robot_id] = np.tile(np.append(xy, 0.0), (len(self.t_s), 1))
        ids = sorted(tracks)
        best = math.inf
        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                d = np.hypot(tracks[a][:, 0] - tracks[b][:, 0], tracks[a][:, 1] - tracks[b][:, 1])
                best = min(best, float(d.min()))
        return best

    def final_error(self, robot_id):
        """(position error m, |heading error| rad) between robot and virtual robot at the end."""
        q, v = self.poses[robot_id][-1], self.virtual[robot_id][-1]
        return float(math.hypot(v[0] - q[0], v[1] - q[1])), abs(float(wrap_angle(v[2] - q[2])))


@dataclass(frozen=True)
class Disturbances:
    """What stands in for the real stack around the controller (all off by default).

    ``noise_xy_m`` / ``noise_theta_rad``: white Gaussian noise on the pose each controller sees.
    ``delay_steps``: commands applied this many control periods late. ``lag_s``: first-order time
    constant of the drive (the robot's speeds follow the commands). ``blind_s`` / ``seen_s``: the
    other robots frozen at their last sighting for ``blind_s`` of every ``blind_s + seen_s``.
    ``initial_offsets`` / ``bias``: robot id -> (dx_m, dy_m, dtheta_rad) added to the initial pose /
    to the pose its controller sees (a constant estimate error). ``mutual``: False hides the
    moving robots from each other (a camera that never sees them). ``withheld``: tuples (from_s,
    to_s, receiver_id, sender_id): in that window of simulated time the receiver gets no report of
    the sender's position (a link cut: one tuple per direction).
    """
    noise_xy_m: float = 0.0
    noise_theta_rad: float = 0.0
    delay_steps: int = 0
    lag_s: float = 0.0
    blind_s: float = 0.0
    seen_s: float = 1.0
    initial_offsets: Dict[int, Tuple[float, float, float]] = field(default_factory=dict)
    bias: Dict[int, Tuple[float, float, float]] = field(default_factory=dict)
    mutual: bool = True
    withheld: Tuple[Tuple[float, float, int, int], ...] = ()

    def reported(self, t_s, receiver_id, sender_id, k):
        """Whether ``receiver_id`` gets a report of ``sender_id`` at step ``k`` (time ``t_s``)."""
        if not self.mutual:
            return False
        if any(a <= t_s < b and (rx, tx) == (receiver_id, sender_id) for a, b, rx, tx in self.withheld):
            return False
        return k == 0 or t_s % (self.blind_s + self.seen_s) >= self.blind_s


class _SimRobot:
    """One moving robot: its controller, true pose, drive state, command queue and log."""

    def __init__(self, spec, params, fixed_obstacles, disturbances, ids, static_ids, arena):
        self.id = spec.id
        self.controller = Controller(params, VirtualRobot(spec.trajectory), fixed_obstacles, static_ids, arena)
        self.tracker = ObstacleTracker(spec.id, ids, "network", params.obstacle_memory_s)
        self.pose = tuple(float(a + b) for a, b in zip(spec.initial_pose,
                                                       disturbances.initial_offsets.get(spec.id, (0.0, 0.0, 0.0))))
        self.bias = disturbances.bias.get(spec.id, (0.0, 0.0, 0.0))
        self.pending = [(0.0, 0.0)] * disturbances.delay_steps
        self.speed = [0.0, 0.0]
        self.log: Dict[str, List] = {"pose": [], "virtual": [], "cmd": []}

    def observed_pose(self, rng, d):
        x, y, theta = (self.pose[0] + self.bias[0], self.pose[1] + self.bias[1], self.pose[2] + self.bias[2])
        if rng is None:
            return (x, y, theta)
        return (x + rng.normal(0.0, d.noise_xy_m), y + rng.normal(0.0, d.noise_xy_m),
                wrap_angle(theta + rng.normal(0.0, d.noise_theta_rad)))

    def control(self, seen_pose, since_start_s, obstacles):
        out = self.controller.step(seen_pose, since_start_s, obstacles)
        self.pending.append((out.v_m_s, out.omega_rad_s))
        command = self.pending.pop(0)
        self.log["pose"].append(self.pose)
        self.log["virtual"].append(out.reference.pose)
        self.log["cmd"].append(command)
        return command

    def move(self, command, follow, dt_s):
        self.speed = [s + follow * (c - s) for s, c in zip(self.speed, command)]
        self.pose = unicycle_motion(self.pose, self.speed[0], self.speed[1], dt_s)


def simulate(scenario, params, duration_s: Optional[float] = None, seed: Optional[int] = None,
             stop_when: Optional[Callable[[float, Dict[int, np.ndarray]], bool]] = None,
             **disturbances) -> SimulationResult:
    """Run every moving robot of ``scenario`` with ``params`` from t = 0 to ``duration_s``
    (default: the scenario's); keyword arguments are the fields of ``Disturbances``; ``seed``
    switches the pose noise on. ``stop_when(t_s, {id: true pose})``, called after every step,
    ends the run early when it returns True (the result then ends at that step)."""
    d = Disturbances(**disturbances)
    duration_s = scenario.duration_s if duration_s is None else duration_s
    dt_s = 1.0 / params.rate_hz
    rng = np.random.default_rng(seed) if seed is not None else None
    statics = {spec.id: np.array(spec.initial_pose[:2]) for spec in scenario.robots if not spec.moving}
    fixed = static_obstacles(scenario.static_obstacles)
    ids = [spec.id for spec in scenario.robots]
    robots = [_SimRobot(spec, params, fixed, d, ids, statics, scenario.arena)
              for spec in scenario.robots if spec.moving]
    follow = 1.0 - math.exp(-dt_s / d.lag_s) if d.lag_s > 0.0 else 1.0
    steps = int(round(duration_s / dt_s)) + 1
    growth = stale_growth(params)
    for k in range(steps):
        t = k * dt_s
        since_start = t - scenario.start_time_s if t >= scenario.start_time_s else None
        for robot in robots:
            for other in robots:
                if other is not robot and d.reported(t, robot.id, other.id, k):
                    robot.tracker.update("network", other.id, other.pose[0], other.pose[1], t)
        commands = []
        for robot in robots:
            others = {i: tuple(xy) for i, xy in statics.items()}
            others.update(robot.tracker.reports(t))
            obstacles = robot_obstacles(others, params.r_m, params.R_m, growth, statics,
                                        robot.tracker.velocities(t))
            commands.append(robot.control(robot.observed_pose(rng, d), since_start, obstacles))
        for robot, command in zip(robots, commands):
            robot.move(command, follow, dt_s)
        if stop_when is not None and stop_when(t, {r.id: r.pose for r in robots}):
            steps = k + 1
            break
    logs = {key: {r.id: np.array(r.log[key]) for r in robots} for key in ("pose", "virtual", "cmd")}
    return SimulationResult(np.arange(steps) * dt_s, logs["pose"], logs["virtual"], logs["cmd"], statics)
