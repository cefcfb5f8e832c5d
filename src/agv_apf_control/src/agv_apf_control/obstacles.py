"""Positions of the other robots for the APF (SPEC Sec. 9), from vision and/or the network.

Vision (the paper): a robot seen by this robot's camera, placed in map through this robot's EKF
pose (DeviceDetection.global), is remembered for ``memory_s`` after its last sighting, because
the camera looks away (at the landmarks) for seconds at a time. Network (beyond the paper): the
other robots' own ``ekf/odom``. ``both`` uses whichever is newer. Times in s, positions in m.
"""
import math
from typing import Dict, Iterable, Optional, Tuple

from agv_apf_control.params import OBSTACLE_SOURCES
from agv_apf_control.potential import Obstacle


class ObstacleTracker:
    """Last known map position of every other robot, by source, with an age limit."""

    def __init__(self, own_id: int, known_ids: Iterable[int], source: str, memory_s: float):
        if source not in OBSTACLE_SOURCES:
            raise ValueError("obstacle source must be one of %s, got %r" % (OBSTACLE_SOURCES, source))
        self.own_id = int(own_id)
        self.known_ids = frozenset(int(i) for i in known_ids)
        self.source = source
        self.memory_s = float(memory_s)
        self._seen: Dict[str, Dict[int, Tuple[float, float, float]]] = {"vision": {}, "network": {}}

    def check(self, robot_id, x_m, y_m) -> Optional[str]:
        """Reason to reject a position report, or None when it is usable."""
        if robot_id == self.own_id:
            return "own id %d" % robot_id
        if robot_id not in self.known_ids:
            return "unknown robot id %r" % (robot_id,)
        if not (math.isfinite(x_m) and math.isfinite(y_m)):
            return "non-finite position of robot %d" % robot_id
        return None

    def update(self, channel, robot_id, x_m, y_m, stamp_s) -> Optional[str]:
        """Store a report of ``channel`` ('vision' or 'network'); returns the rejection reason or None."""
        reason = self.check(robot_id, x_m, y_m)
        if reason is None:
            self._seen[channel][int(robot_id)] = (float(x_m), float(y_m), float(stamp_s))
        return reason

    def _channels(self):
        return ("vision", "network") if self.source == "both" else (self.source,)

    def positions(self, now_s) -> Dict[int, Tuple[float, float]]:
        """Robot id -> (x_m, y_m) of every robot reported within ``memory_s`` before ``now_s``."""
        newest: Dict[int, Tuple[float, float, float]] = {}
        for channel in self._channels():
            for robot_id, entry in self._seen[channel].items():
                if now_s - entry[2] > self.memory_s:
                    continue
                if robot_id not in newest or entry[2] > newest[robot_id][2]:
                    newest[robot_id] = entry
        return {robot_id: (e[0], e[1]) for robot_id, e in newest.items()}


def robot_obstacles(positions: Dict[int, Tuple[float, float]], r_m, R_m):
    """Other robots as APF obstacles (key = robot id) with the robot-robot r and R of Eq. 50."""
    return [Obstacle(robot_id, xy[0], xy[1], r_m, R_m) for robot_id, xy in sorted(positions.items())]


def static_obstacles(scenario_obstacles):
    """Scenario static obstacles (agv_common.config.StaticObstacle) as APF obstacles, key -1, -2, ..."""
    return [Obstacle(-(k + 1), o.x, o.y, o.r, o.R) for k, o in enumerate(scenario_obstacles)]
