"""Kinematic paper mode: controllers, trackers, perception trees and cameras in one loop (bench and tests only).

agv_apf_control.simulation models what a robot knows of the others as their true positions, frozen
part of the time (``blind_s`` of every ``blind_s + seen_s``). In paper mode (issue 22) a robot knows
another one only when its own camera saw it, and where the camera looks is this package's tree.
Here every moving robot of the scenario runs, at the same rates as the stack:

- its ``agv_apf_control`` Controller at the control rate on its noisy pose (``noise_xy_m``,
  ``noise_theta_rad``: the EKF's error), commands applied ``delay_steps`` control periods late
  through a first-order drive lag ``lag_s`` (the latency case of agv_apf_control's bench);
- its own ``RobotTracker`` (control.yaml's tracker parameters) as the control node's obstacles
  (``tracked_obstacles``: predicted position, r and R grown by the position uncertainty);
- its ``PerceptionTree`` (bt.yaml) ticked at ``tick_rate_hz`` on the same noisy pose, its goal
  followed by the servo at its speed limit;
- a camera at the camera rate: another robot (moving or static) whose device centre lies inside the
  horizontal view and within ``camera_range_m`` is detected; its relative position (true, plus
  ``relative_noise_m`` white noise) composed with the observer's noisy pose is the sighting both
  the tracker and the tree get (no other robot's pose from anywhere else).

The EKF itself is not simulated (the pose noise stands in for it), nor occlusion or image latency.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from agv_apf_control.controller import Controller
from agv_apf_control.obstacles import static_obstacles, tracked_obstacles
from agv_apf_control.robot_tracker import RobotTracker, tracker_params
from agv_apf_control.virtual_robot import VirtualRobot, unicycle_motion
from agv_bt.aiming import camera_bearing, point_in_base
from agv_bt.inputs import DeviceSighting
from agv_bt.risk import OwnMotion
from agv_bt.search import half_fov_rad
from agv_bt.tree import PerceptionTree
from agv_common.angles import wrap_angle
from agv_common.device import diamond_side_m
from agv_common.transforms import compose2d

BASE_RATE_HZ = 60.0     # integration step: the control (20 Hz), camera (15 Hz) and tick (10 Hz) rates divide it


@dataclass
class PaperRun:
    """Sampled at the base rate: true poses (N, 3) per robot (static ones too), the virtual poses of the
    moving ones, and per moving robot the first time it detected each other robot (s)."""
    t_s: np.ndarray
    poses: Dict[int, np.ndarray]
    virtual: Dict[int, np.ndarray]
    first_seen_s: Dict[int, Dict[int, float]] = field(default_factory=dict)
    actives: Dict[int, List[str]] = field(default_factory=dict)

    def distance(self, a, b):
        return np.hypot(self.poses[a][:, 0] - self.poses[b][:, 0], self.poses[a][:, 1] - self.poses[b][:, 1])

    def min_distance_m(self):
        ids = sorted(self.poses)
        return min(float(self.distance(a, b).min()) for i, a in enumerate(ids) for b in ids[i + 1:])

    def final_error_m(self, robot_id):
        q, v = self.poses[robot_id][-1], self.virtual[robot_id][-1]
        return float(math.hypot(v[0] - q[0], v[1] - q[1]))

    def seen_before_R(self, a, b, R_m):
        """Whether moving robot ``a`` had detected ``b`` before they first came within R (True if never within R)."""
        inside = np.flatnonzero(self.distance(a, b) < R_m)
        if not len(inside):
            return True
        seen = self.first_seen_s.get(a, {}).get(b)
        return seen is not None and seen <= self.t_s[inside[0]]


class _Robot:
    def __init__(self, spec, scenario, control, bt_params, hardware, statics, offset):
        self.id = spec.id
        self.plan = VirtualRobot(spec.trajectory)
        self.controller = Controller(control, self.plan, static_obstacles(scenario.static_obstacles), statics)
        ids = [r.id for r in scenario.robots]
        self.tracker = RobotTracker(spec.id, ids, statics, tracker_params(control))
        self.tree = PerceptionTree(bt_params, scenario.landmarks.items, hardware, spec.id, statics, scenario.arena,
                                   namespace="/bt/robot%d" % spec.id,     # one blackboard namespace per tree
                                   diamond_side_m=diamond_side_m(scenario.landmarks))
        self.tree.inputs.set_own_motion(OwnMotion(self.plan))       # before the start: the plan from its beginning
        self.pose = tuple(float(a + b) for a, b in zip(spec.initial_pose, offset))
        self.theta_p = 0.0
        self.goal = 0.0
        self.speed = [0.0, 0.0]
        self.command = (0.0, 0.0)
        self.seen_pose = self.pose
        self.first_seen: Dict[int, float] = {}
        self.actives: List[str] = []


def simulate_paper(scenario, control, bt_params, hardware, seed=0, noise_xy_m=0.0, noise_theta_rad=0.0,
                   delay_steps=0, lag_s=0.0, camera_range_m=2.5, relative_noise_m=0.01, pose_sigma_m=0.005,
                   initial_offsets=None, duration_s: Optional[float] = None) -> PaperRun:
    """Run the scenario in kinematic paper mode (module doc). ``control``: agv_apf_control ControlParams;
    ``bt_params``: BtParams; ``pose_sigma_m``: the EKF position std the trees are told (landmark need)."""
    rng = np.random.default_rng(seed)
    duration_s = scenario.duration_s if duration_s is None else duration_s
    statics = [r.id for r in scenario.robots if not r.moving]
    static_pose = {r.id: tuple(r.initial_pose) for r in scenario.robots if not r.moving}
    offsets = initial_offsets or {}
    robots = [_Robot(spec, scenario, control, bt_params, hardware, statics, offsets.get(spec.id, (0.0, 0.0, 0.0)))
              for spec in scenario.robots if spec.moving]
    dt = 1.0 / BASE_RATE_HZ
    control_every = max(1, int(round(BASE_RATE_HZ / control.rate_hz)))
    camera_every = max(1, int(round(BASE_RATE_HZ / hardware.camera.rate_hz)))
    tick_every = max(1, int(round(BASE_RATE_HZ * bt_params.tick_period_s)))
    follow = 1.0 - math.exp(-dt / lag_s) if lag_s > 0.0 else 1.0
    pending = {r.id: [(0.0, 0.0)] * delay_steps for r in robots}
    half_fov = half_fov_rad(hardware.camera)
    servo_step = hardware.servo.max_speed_rad_s * dt
    device_z = hardware.hexagon.center_z_m
    rel_cov = np.eye(2) * relative_noise_m ** 2
    steps = int(round(duration_s * BASE_RATE_HZ)) + 1
    log_t, log_pose = [], {r.id: [] for r in robots}
    log_virtual = {r.id: [] for r in robots}
    for k in range(steps):
        t = k * dt
        since_start = t - scenario.start_time_s if t >= scenario.start_time_s else None
        true = {r.id: r.pose for r in robots}
        true.update(static_pose)
        if k % control_every == 0:
            for r in robots:
                r.seen_pose = (r.pose[0] + rng.normal(0.0, noise_xy_m), r.pose[1] + rng.normal(0.0, noise_xy_m),
                               wrap_angle(r.pose[2] + rng.normal(0.0, noise_theta_rad)))
        if k % camera_every == 0:
            for r in robots:
                _camera(r, true, t, half_fov, camera_range_m, device_z, hardware, rng, relative_noise_m, rel_cov)
        if k % tick_every == 0:
            for r in robots:
                if since_start is not None and r.tree.inputs.own_motion().start_s is None:
                    r.tree.inputs.set_own_motion(OwnMotion(r.plan, scenario.start_time_s))
                r.tree.inputs.set_pose(*r.seen_pose)
                r.tree.inputs.set_pose_sigma(pose_sigma_m)
                r.tree.inputs.set_platform_angle(r.theta_p)
                goal, active = r.tree.tick(t)
                r.goal = r.goal if goal is None else goal
                r.actives.append(active)
        if k % control_every == 0:
            for r in robots:
                obstacles = tracked_obstacles(r.tracker.estimates(t), control.r_m, control.R_m)
                out = r.controller.step(r.seen_pose, since_start, obstacles)
                pending[r.id].append((out.v_m_s, out.omega_rad_s))
                r.command = pending[r.id].pop(0)
                r.virtual = out.reference.pose
        log_t.append(t)
        for r in robots:
            log_pose[r.id].append(r.pose)
            log_virtual[r.id].append(r.virtual)
            r.theta_p += min(max(r.goal - r.theta_p, -servo_step), servo_step)
            r.speed = [s + follow * (c - s) for s, c in zip(r.speed, r.command)]
            r.pose = unicycle_motion(r.pose, r.speed[0], r.speed[1], dt)
    poses = {rid: np.array(p) for rid, p in log_pose.items()}
    for rid, pose in static_pose.items():
        poses[rid] = np.tile(np.array(pose, float), (len(log_t), 1))
    return PaperRun(np.array(log_t), poses, {rid: np.array(v) for rid, v in log_virtual.items()},
                    {r.id: dict(r.first_seen) for r in robots}, {r.id: r.actives for r in robots})


def _camera(r, true, t, half_fov, range_m, device_z, hardware, rng, relative_noise_m, rel_cov):
    """One image of robot ``r``: every other robot in view and range becomes a sighting (module doc)."""
    for other_id, other in true.items():
        if other_id == r.id:
            continue
        point = point_in_base(r.pose, (other[0], other[1], device_z))
        distance = math.hypot(point[0], point[1])
        bearing = camera_bearing(point, r.theta_p, hardware)
        if distance > range_m or abs(bearing) >= half_fov:
            continue
        rel = (point[0] + rng.normal(0.0, relative_noise_m), point[1] + rng.normal(0.0, relative_noise_m))
        x, y, _ = compose2d(r.seen_pose, (rel[0], rel[1], 0.0))
        r.first_seen.setdefault(other_id, t)
        cov = rel_cov
        r.tracker.update(other_id, x, y, cov, t)
        r.tree.inputs.add_sighting(DeviceSighting(other_id, t, bearing, distance, r.theta_p, (x, y), cov.tolist()))
