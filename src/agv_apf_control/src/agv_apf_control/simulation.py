"""Closed-loop kinematic simulation of a scenario (tests and bench only; no ROS, no sensors).

Every moving robot integrates the unicycle (Eq. 53) exactly under a zero-order hold of its own
``Controller`` command, at the controller's rate. Static robots of the scenario are obstacles at
their initial poses; the other moving robots are obstacles at their current (true) positions.
Optional seeded Gaussian noise on the pose each controller sees, and a delay of whole control
periods on the commands, stand in for EKF error and latency. ``blind_s`` / ``seen_s`` model the
camera of the behaviour tree: in every cycle the other robots' positions are frozen at their last
sighting for ``blind_s`` (camera on the landmarks, the controller's obstacle memory), then
followed for ``seen_s``.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from agv_apf_control.controller import Controller
from agv_apf_control.obstacles import robot_obstacles, static_obstacles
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


def _observed(pose, rng, noise_xy_m, noise_theta_rad):
    if rng is None:
        return tuple(pose)
    return (pose[0] + rng.normal(0.0, noise_xy_m), pose[1] + rng.normal(0.0, noise_xy_m),
            wrap_angle(pose[2] + rng.normal(0.0, noise_theta_rad)))


def simulate(scenario, params, duration_s: Optional[float] = None, seed: Optional[int] = None,
             noise_xy_m=0.0, noise_theta_rad=0.0, delay_steps=0, initial_offsets=None,
             blind_s=0.0, seen_s=1.0, lag_s=0.0, bias=None, mutual=True) -> SimulationResult:
    """Run every moving robot of ``scenario`` with ``params`` from t = 0 to ``duration_s``.

    ``initial_offsets``: robot id -> (dx_m, dy_m, dtheta_rad) added to the initial pose.
    ``lag_s``: first-order time constant of the drive (the robot's speeds follow the commands).
    ``bias``: robot id -> (dx_m, dy_m, dtheta_rad), a constant error of the pose its controller sees.
    ``mutual``: False hides the moving robots from each other (a camera that never sees them).
    """
    duration_s = scenario.duration_s if duration_s is None else duration_s
    dt_s = 1.0 / params.rate_hz
    rng = np.random.default_rng(seed) if seed is not None else None
    movers = [spec for spec in scenario.robots if spec.moving]
    statics = {spec.id: np.array(spec.initial_pose[:2]) for spec in scenario.robots if not spec.moving}
    fixed = static_obstacles(scenario.static_obstacles)
    controllers = {s.id: Controller(params, VirtualRobot(s.trajectory), fixed) for s in movers}
    offsets = initial_offsets or {}
    pose = {s.id: np.add(s.initial_pose, offsets.get(s.id, (0.0, 0.0, 0.0))) for s in movers}
    pending = {s.id: [(0.0, 0.0)] * delay_steps for s in movers}
    speed = {s.id: np.zeros(2) for s in movers}
    bias = bias or {}
    follow = 1.0 - math.exp(-dt_s / lag_s) if lag_s > 0.0 else 1.0
    steps = int(round(duration_s / dt_s)) + 1
    log: Dict[str, Dict[int, List]] = {"pose": {}, "virtual": {}, "cmd": {}}
    for s in movers:
        for key in log:
            log[key][s.id] = []
    sighted = {i: (q[0], q[1]) for i, q in pose.items()}
    for k in range(steps):
        t = k * dt_s
        since_start = t - scenario.start_time_s if t >= scenario.start_time_s else None
        if t % (blind_s + seen_s) >= blind_s:
            sighted = {i: (q[0], q[1]) for i, q in pose.items()}
        commands = {}
        for robot_id, controller in controllers.items():
            others = {i: tuple(xy) for i, xy in statics.items()}
            if mutual:
                others.update({i: xy for i, xy in sighted.items() if i != robot_id})
            obstacles = robot_obstacles(others, params.r_m, params.R_m)
            seen = _observed(np.add(pose[robot_id], bias.get(robot_id, (0.0, 0.0, 0.0))), rng, noise_xy_m,
                             noise_theta_rad)
            out = controller.step(seen, since_start, obstacles)
            pending[robot_id].append((out.v_m_s, out.omega_rad_s))
            commands[robot_id] = pending[robot_id].pop(0)
            log["pose"][robot_id].append(tuple(pose[robot_id]))
            log["virtual"][robot_id].append(out.reference.pose)
            log["cmd"][robot_id].append(commands[robot_id])
        for robot_id, command in commands.items():
            speed[robot_id] += follow * (np.asarray(command) - speed[robot_id])
            pose[robot_id] = np.array(unicycle_motion(pose[robot_id], speed[robot_id][0], speed[robot_id][1], dt_s))
    return SimulationResult(np.arange(steps) * dt_s, {i: np.array(p) for i, p in log["pose"].items()},
                            {i: np.array(p) for i, p in log["virtual"].items()},
                            {i: np.array(p) for i, p in log["cmd"].items()}, statics)
