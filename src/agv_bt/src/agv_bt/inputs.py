"""What the tree knows: blackboard keys, device sightings and the platform-angle history (no ROS).

The ROS node's subscribers (and the unit tests) write the inputs with ``InputWriter``; the
tree's leaves only read them through their own blackboard clients. All keys live under the
``/bt`` namespace of py_trees' blackboard:

| key | type | written by | meaning |
|---|---|---|---|
| ``now_s`` | float | tick driver, before each tick | current time, s (ROS time or a fake clock) |
| ``pose`` | (x, y, theta) or None | ``ekf/odom`` | EKF pose of this robot in map, m, m, rad |
| ``pose_sigma_m`` | float or None | ``ekf/odom`` | largest std of the EKF position, m (the landmark phase's need) |
| ``tracker`` | agv_apf_control RobotTracker | ``aruco/devices`` | every other robot seen, a Kalman filter each (risk) |
| ``coverage`` | search.Coverage or None | tick driver, each tick | when the camera swept each sector (search) |
| ``own_motion`` | risk.OwnMotion | ``/experiment/start``, ``ekf/odom`` | this robot's planned displacement (risk) |
| ``platform_angle_rad`` | float or None | ``platform/joint_states`` | measured theta_p, rad |
| ``sightings`` | dict robot_id -> DeviceSighting | ``aruco/devices`` | last sighting of each other robot |
| ``goal_angle_rad`` | float or None | the running action | platform goal to publish, rad |
| ``active`` | str | the running action | its name (published on ``bt/active``) |
| ``lost`` | dict robot_id -> stamp s | "Look towards Closest Robot" | sightings up to this stamp are forgotten |
"""
import bisect
import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import py_trees

from agv_bt.risk import OwnMotion

NAMESPACE = "/bt"
NOW = "now_s"
POSE = "pose"
POSE_SIGMA = "pose_sigma_m"
TRACKER = "tracker"
OWN_MOTION = "own_motion"
COVERAGE = "coverage"
PLATFORM_ANGLE = "platform_angle_rad"
SIGHTINGS = "sightings"
GOAL = "goal_angle_rad"
ACTIVE = "active"
LOST = "lost"
INPUT_KEYS = (NOW, POSE, PLATFORM_ANGLE, SIGHTINGS, POSE_SIGMA, TRACKER, OWN_MOTION, COVERAGE)
OUTPUT_KEYS = (GOAL, ACTIVE, LOST)


@dataclass(frozen=True)
class DeviceSighting:
    """One other robot's device in one image (from ``agv_msgs/DeviceDetection``).

    ``bearing_rad``: atan2(x, z) of its centre in the camera frame (the PID input).
    ``distance_m``: |relative (x, y)| in this robot's base_link ("closest" is decided on it).
    ``theta_p_rad``: this robot's platform angle when the image was taken, or None if unknown.
    ``position_map``: (x, y) of the seen robot in map (this robot's EKF pose + relative), m, or
    None without a pose: where to look again for a robot remembered but out of view.
    ``covariance_map``: ((xx, xy), (xy, yy)) of ``position_map``, m^2 (the observer's EKF pose and the
    detection's relative covariance composed), or None (the tracker's floor is used).
    """
    robot_id: int
    stamp_s: float
    bearing_rad: float
    distance_m: float
    theta_p_rad: Optional[float] = None
    position_map: Optional[Tuple[float, float]] = None
    covariance_map: Optional[Tuple[Tuple[float, float], Tuple[float, float]]] = None


def remembered(sightings, lost, now_s, memory_s):
    """Sightings at most ``memory_s`` old and newer than their robot's ``lost`` stamp (id -> sighting)."""
    return {rid: s for rid, s in sightings.items()
            if now_s - s.stamp_s <= memory_s and s.stamp_s > lost.get(rid, -math.inf)}


def blackboard_client(name, read=(), write=(), namespace=NAMESPACE):
    """A py_trees blackboard client on ``namespace`` (default ``/bt``) with the given key access."""
    client = py_trees.blackboard.Client(name=name, namespace=namespace)
    for key in read:
        client.register_key(key=key, access=py_trees.common.Access.READ)
    for key in write:
        client.register_key(key=key, access=py_trees.common.Access.WRITE)
    return client


def is_finite(*values):
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


class InputWriter:
    """Writes the tree's inputs; rejects non-finite values (returns False) instead of storing them.

    ``tracker``: the agv_apf_control.robot_tracker.RobotTracker every sighting with a map position
    is fused into (the risk policy reads it).
    """

    def __init__(self, tracker, name="inputs", coverage=None, namespace=NAMESPACE):
        self.client = blackboard_client(name, write=INPUT_KEYS + OUTPUT_KEYS, namespace=namespace)
        self.tracker = tracker
        self.coverage = coverage
        self.client.set(COVERAGE, coverage)
        self.client.set(NOW, 0.0)
        self.client.set(POSE, None)
        self.client.set(POSE_SIGMA, None)
        self.client.set(TRACKER, tracker)
        self.client.set(OWN_MOTION, OwnMotion())
        self.client.set(PLATFORM_ANGLE, None)
        self.client.set(SIGHTINGS, {})
        self.client.set(GOAL, None)
        self.client.set(ACTIVE, "")
        self.client.set(LOST, {})

    def set_now(self, now_s):
        self.client.set(NOW, float(now_s))

    def set_pose(self, x_m, y_m, theta_rad):
        if not is_finite(x_m, y_m, theta_rad):
            return False
        self.client.set(POSE, (float(x_m), float(y_m), float(theta_rad)))
        return True

    def set_pose_sigma(self, sigma_m):
        if not is_finite(sigma_m) or sigma_m < 0.0:
            return False
        self.client.set(POSE_SIGMA, float(sigma_m))
        return True

    def set_own_motion(self, own_motion):
        self.client.set(OWN_MOTION, own_motion)

    def own_motion(self):
        return self.client.get(OWN_MOTION)

    def set_platform_angle(self, theta_p_rad):
        if not is_finite(theta_p_rad):
            return False
        self.client.set(PLATFORM_ANGLE, float(theta_p_rad))
        return True

    def add_sighting(self, sighting):
        """Store the newest sighting of its robot (an older stamp than the stored one is ignored)."""
        if not is_finite(sighting.stamp_s, sighting.bearing_rad, sighting.distance_m):
            return False
        if sighting.theta_p_rad is not None and not is_finite(sighting.theta_p_rad):
            return False
        if sighting.position_map is not None and not is_finite(*sighting.position_map):
            return False
        if sighting.position_map is not None:
            cov = np.zeros((2, 2)) if sighting.covariance_map is None else np.asarray(sighting.covariance_map, float)
            if self.tracker.update(sighting.robot_id, sighting.position_map[0], sighting.position_map[1], cov,
                                   sighting.stamp_s) is not None:
                return False
        sightings = dict(self.client.get(SIGHTINGS))  # copy on write: readers never see a half-updated dict
        old = sightings.get(sighting.robot_id)
        if old is None or sighting.stamp_s >= old.stamp_s:
            sightings[sighting.robot_id] = sighting
        self.client.set(SIGHTINGS, sightings)
        return True

    def observe_view(self):
        """Tell the coverage memory where the camera looks now (EKF pose + measured platform angle)."""
        if self.coverage is not None:
            self.coverage.observe(self.client.get(NOW), self.client.get(POSE), self.client.get(PLATFORM_ANGLE))

    def forget_robots(self):
        self.tracker.forget()
        if self.coverage is not None:
            self.coverage.forget()
        self.client.set(SIGHTINGS, {})
        self.client.set(LOST, {})

    def pose(self):
        """The stored EKF pose (x, y, theta) or None."""
        return self.client.get(POSE)

    def outputs(self):
        """(goal_angle_rad or None, active name) written by the last tick."""
        return self.client.get(GOAL), self.client.get(ACTIVE)


class AngleHistory:
    """Recent (stamp s, theta_p rad) samples; ``at(t)`` interpolates the platform angle at t."""

    def __init__(self, max_age_s):
        self.max_age_s = max_age_s
        self.stamps = []
        self.angles = []

    def add(self, stamp_s, angle_rad):
        if self.stamps and stamp_s < self.stamps[-1]:  # time went back (sim restart): start over
            self.stamps, self.angles = [], []
        self.stamps.append(stamp_s)
        self.angles.append(angle_rad)
        first = bisect.bisect_left(self.stamps, stamp_s - self.max_age_s)
        if first > 0:
            del self.stamps[:first]
            del self.angles[:first]

    def at(self, stamp_s):
        """Platform angle at ``stamp_s`` (linear between samples, the end value outside), or None."""
        if not self.stamps:
            return None
        i = bisect.bisect_left(self.stamps, stamp_s)
        if i == 0:
            return self.angles[0]
        if i == len(self.stamps):
            return self.angles[-1]
        t0, t1 = self.stamps[i - 1], self.stamps[i]
        a0, a1 = self.angles[i - 1], self.angles[i]
        return a1 if t1 == t0 else a0 + (a1 - a0) * (stamp_s - t0) / (t1 - t0)
