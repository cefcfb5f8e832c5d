"""Positions of the other robots for the APF (SPEC Sec. 9), from vision and/or the network.

The control node tracks them with ``robot_tracker`` and makes obstacles of the predictions with
``tracked_obstacles``; ``ObstacleTracker`` + ``StaleGrowth`` (last report, reachable-set growth)
are what the kinematic simulation uses. Channels by perception mode: ``CHANNELS``.

Vision (the paper): a robot seen by this robot's camera, placed in map through this robot's EKF
pose (DeviceDetection.global), is remembered for ``memory_s`` after its last sighting, because
the camera looks away (at the landmarks) for seconds at a time. Network (beyond the paper): the
other robots' own ``ekf/odom``. ``both`` uses whichever is newer. Times in s, positions in m.

Beyond the paper: a remembered position is as old as its report, and the robot it belongs to
may have driven on since. ``StaleGrowth`` grows the r and R of Eq. 50 of such an obstacle by a
bound on how far it can have moved (a reachable-set bound), so a stale obstacle is never treated
as current (issue 10: a 5 s WiFi cut mid-encounter brought two robots closer than r).
"""
import math
from dataclasses import dataclass
from typing import Dict, Iterable, Optional, Tuple

from agv_apf_control.params import PERCEPTION_MODES
from agv_apf_control.potential import Obstacle

#: The report channels each perception mode uses: paper = this robot's camera only.
CHANNELS = {"paper": ("vision",), "network": ("network",), "both": ("vision", "network")}
#: ObstacleTracker.velocities: least time between the two reports it differences, s
VELOCITY_BASELINE_S = 0.5


class ObstacleTracker:
    """Last known map position of every other robot, by source, with an age limit."""

    def __init__(self, own_id: int, known_ids: Iterable[int], source: str, memory_s: float):
        if source not in PERCEPTION_MODES:
            raise ValueError("perception must be one of %s, got %r" % (PERCEPTION_MODES, source))
        self.own_id = int(own_id)
        self.known_ids = frozenset(int(i) for i in known_ids)
        self.source = source
        self.memory_s = float(memory_s)
        self._seen: Dict[str, Dict[int, Tuple[float, float, float]]] = {"vision": {}, "network": {}}
        # per channel and robot: its reports of the last 2 x VELOCITY_BASELINE_S (velocities)
        self._history: Dict[str, Dict[int, list]] = {"vision": {}, "network": {}}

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
            entry = (float(x_m), float(y_m), float(stamp_s))
            self._seen[channel][int(robot_id)] = entry
            history = [e for e in self._history[channel].get(int(robot_id), [])
                       if stamp_s - 2.0 * VELOCITY_BASELINE_S <= e[2] < stamp_s]
            self._history[channel][int(robot_id)] = history + [entry]
        return reason

    def velocities(self, now_s) -> Dict[int, Tuple[float, float]]:
        """Robot id -> (vx_m_s, vy_m_s): the newest report minus an older one (at least
        ``VELOCITY_BASELINE_S`` before it) over their time difference, for the robots of ``reports``
        (0, 0 without an older report)."""
        out = {}
        for robot_id in self.reports(now_s):
            histories = [self._history[c].get(robot_id, []) for c in CHANNELS[self.source]]
            history = max((h for h in histories if h), key=lambda h: h[-1][2])
            new = history[-1]
            old = [e for e in history if e[2] <= new[2] - VELOCITY_BASELINE_S]
            out[robot_id] = (0.0, 0.0)
            if old:
                dt = new[2] - old[-1][2]
                out[robot_id] = ((new[0] - old[-1][0]) / dt, (new[1] - old[-1][1]) / dt)
        return out

    def reports(self, now_s) -> Dict[int, Tuple[float, float, float]]:
        """Robot id -> (x_m, y_m, age_s) of the newest report of every robot reported within
        ``memory_s`` before ``now_s``; age_s = now_s - the report's stamp (clamped at 0)."""
        newest: Dict[int, Tuple[float, float, float]] = {}
        for channel in CHANNELS[self.source]:
            for robot_id, entry in self._seen[channel].items():
                if now_s - entry[2] > self.memory_s:
                    continue
                if robot_id not in newest or entry[2] > newest[robot_id][2]:
                    newest[robot_id] = entry
        return {robot_id: (e[0], e[1], max(0.0, now_s - e[2])) for robot_id, e in newest.items()}

    def positions(self, now_s) -> Dict[int, Tuple[float, float]]:
        """Robot id -> (x_m, y_m) of every robot reported within ``memory_s`` before ``now_s``."""
        return {robot_id: (e[0], e[1]) for robot_id, e in self.reports(now_s).items()}


@dataclass(frozen=True)
class StaleGrowth:
    """Margin added to r and R (Eq. 50) of a robot last reported ``age_s`` ago (beyond the paper).

    margin_m = min(max_m, rate_m_s * max(0, age_s - grace_s)): ``rate_m_s`` bounds the other
    robot's speed (its max_v), so it is within margin_m of where it was reported (reachable-set
    bound); ``grace_s`` is about the report period, so fresh reports are used as they are;
    ``max_m`` caps the margin of a long-stale robot. rate 0 recovers the paper's obstacle.
    """
    rate_m_s: float
    grace_s: float
    max_m: float

    def margin_m(self, age_s):
        return min(self.max_m, self.rate_m_s * max(0.0, age_s - self.grace_s))


#: No growth: every report is used as if current (the paper's obstacle).
NO_GROWTH = StaleGrowth(0.0, 0.0, 0.0)


def stale_growth(params):
    """The ``StaleGrowth`` of a ControlParams (stale_growth_m_s, stale_grace_s, stale_growth_max_m)."""
    return StaleGrowth(params.stale_growth_m_s, params.stale_grace_s, params.stale_growth_max_m)


def robot_obstacles(positions: Dict[int, Tuple[float, ...]], r_m, R_m, growth: StaleGrowth = NO_GROWTH,
                    static_ids: Iterable[int] = (), velocities: Optional[Dict[int, Tuple[float, float]]] = None):
    """Other robots as APF obstacles (key = robot id) with the robot-robot r and R of Eq. 50.

    ``positions``: id -> (x_m, y_m) or (x_m, y_m, age_s). With an age, r and R both grow by
    ``growth.margin_m(age_s)`` (the width R - r of the potential is kept), except for
    ``static_ids`` (robots the scenario declares static: they cannot have moved). ``velocities``:
    id -> (vx_m_s, vy_m_s), the obstacles' velocities (absent: 0).
    """
    static = frozenset(static_ids)
    obstacles = []
    for robot_id, report in sorted(positions.items()):
        margin = growth.margin_m(report[2]) if len(report) > 2 and robot_id not in static else 0.0
        v = (velocities or {}).get(robot_id, (0.0, 0.0)) if robot_id not in static else (0.0, 0.0)
        obstacles.append(Obstacle(robot_id, report[0], report[1], r_m + margin, R_m + margin, v[0], v[1], margin))
    return obstacles


def tracked_obstacles(estimates, r_m, R_m):
    """Tracked robots (robot_tracker.TargetEstimate by id) as APF obstacles at their predicted
    position, r and R of Eq. 50 both grown by the estimate's ``margin_m`` (position uncertainty)."""
    return [Obstacle(robot_id, e.x_m, e.y_m, r_m + e.margin_m, R_m + e.margin_m, e.vx_m_s, e.vy_m_s, e.margin_m)
            for robot_id, e in sorted(estimates.items())]


def static_obstacles(scenario_obstacles):
    """Scenario static obstacles (agv_common.config.StaticObstacle) as APF obstacles, key -1, -2, ..."""
    return [Obstacle(-(k + 1), o.x, o.y, o.r, o.R) for k, o in enumerate(scenario_obstacles)]
