"""Everything ekf_node does between messages and publishers, without ROS.

Ticks become checked encoder intervals (``encoders.TickConverter``), which feed both the filter
(``filter.Localizer``) and the encoder-only dead reckoning of the odom frame. The output is the
fused pose in map, the odom pose and map->odom = fused (+) inverse(odom), so that
map->odom->base_link equals the fused pose (REP 105). Initialisation follows ``init_from``.

Plausibility (``agv_common.plausibility``, issue 20): with the receiving node's clock ``now_s``,
ticks and landmark fixes stamped beyond the future tolerance or older than the age limit are
rejected (a future stamp would make every later real reading out of order); a landmark message
with more observations than ``max_array_length`` is rejected whole; ``set_pose`` outside the
arena plus its margin, or with a quaternion that is not a unit, upright one, is refused. Each is
counted by reason (``ticks_rejected_stamp_future``, ``set_pose_rejected_outside_arena``, ...).
"""
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from agv_common import plausibility
from agv_common.transforms import compose2d, inverse2d, yaw_from_quaternion
from agv_ekf import encoders, filter as ekf_filter
from agv_ekf.filter import Localizer, is_spd, pose_of
from agv_ekf.models import dead_reckon

REJECTED_UNKNOWN_ID = "rejected_unknown_id"
REJECTED_MALFORMED = "rejected_malformed"


@dataclass(frozen=True)
class Output:
    """One estimate: stamp (s), state x (5,), covariance P (5, 5), odom pose and map->odom pose."""
    t_s: float
    x: np.ndarray
    P: np.ndarray
    odom_pose: Tuple[float, float, float]
    map_to_odom: Tuple[float, float, float]


@dataclass(frozen=True)
class LandmarkFix:
    """One LandmarkObservation as plain values: id, robot pose in map (m, m, rad), covariance (9,)."""
    landmark_id: int
    pose: Tuple[float, float, float]
    covariance: Tuple[float, ...]


class EkfPipeline:
    """Ticks and landmark fixes in; fused pose, odom pose and map->odom out."""

    def __init__(self, params, drive, initial_pose=None, landmark_ids=None, bounds=None):
        """``bounds``: agv_common.plausibility.Bounds of this robot (None: no arena check, default tolerances)."""
        if params.init_from == "scenario" and initial_pose is None:
            raise ValueError("init_from: scenario needs the robot's initial_pose from /scenario")
        self.params = params
        self.initial_pose = initial_pose
        self.landmark_ids = None if landmark_ids is None else frozenset(landmark_ids)
        self.drive = drive
        self.bounds = bounds
        self.tolerances = bounds.tolerances if bounds is not None else plausibility.Tolerances()
        self.extra_counters = {"landmark_" + REJECTED_UNKNOWN_ID: 0, "landmark_" + REJECTED_MALFORMED: 0,
                               "set_pose_accepted": 0, "set_pose_rejected": 0, "time_jumps": 0}
        for what, reasons in (("ticks", (plausibility.STAMP_FUTURE, plausibility.STAMP_OLD)),
                              ("landmark", (plausibility.STAMP_FUTURE, plausibility.STAMP_OLD, plausibility.TOO_LARGE)),
                              ("set_pose", (plausibility.OUTSIDE_ARENA, plausibility.BAD_QUATERNION,
                                            plausibility.STAMP_FUTURE, plausibility.STAMP_OLD))):
            self.extra_counters.update({"%s_rejected_%s" % (what, r): 0 for r in reasons})
        self._start()

    def _start(self):
        self.ticks = encoders.TickConverter(self.drive, self.params.tick_jump_margin, self.params.tick_jump_slack_ticks)
        self.localizer = Localizer(self.params)
        self.odom_pose = (0.0, 0.0, 0.0)
        self.odom_time_s = None

    def restart(self):
        """Start over as at launch (the clock jumped back: a restarted simulation or a looped bag)."""
        self._start()
        self.extra_counters["time_jumps"] += 1

    @property
    def counters(self):
        merged = dict(self.ticks.counters)
        merged.update(self.localizer.counters)
        merged.update(self.extra_counters)
        return merged

    def rejection_count(self):
        """Sum of every counter of a rejected input."""
        return sum(v for k, v in self.counters.items() if "rejected" in k)

    # ------------------------------------------------------------------ inputs

    def _implausible(self, what, problem):
        """Count a plausibility ``problem`` of input ``what``; returns its detail, None when plausible."""
        if problem is None:
            return None
        self.extra_counters["%s_rejected_%s" % (what, problem[0])] += 1
        return "%s: %s" % problem

    def on_ticks(self, t_s, left, right, now_s=None):
        """One wheel_ticks reading (``now_s``: the node's clock, None: no stamp check); returns the
        TickResult (status encoders.OK means a new output)."""
        if now_s is not None and np.isfinite(t_s):
            detail = self._implausible("ticks", plausibility.stamp_problem(t_s, now_s, self.tolerances))
            if detail is not None:
                return encoders.TickResult(encoders.IMPLAUSIBLE, detail=detail)
        result = self.ticks.push(t_s, left, right)
        if result.status == encoders.FIRST:
            self.odom_time_s = t_s
            if self.params.init_from == "scenario" and not self.localizer.initialised:
                self.localizer.reset_prior(t_s, self.initial_pose)
        elif result.status == encoders.OK:
            interval = result.interval
            self.odom_pose = dead_reckon(self.odom_pose, interval.v_m_s, interval.omega_rad_s, interval.dt_s)
            self.odom_time_s = interval.t_end_s
            if self.localizer.initialised:
                self.localizer.add_encoder(interval)
        return result

    def on_landmarks(self, t_s, fixes, frame_id, now_s=None):
        """All fixes of one image (stamp ``t_s``, frame ``frame_id``, ``now_s``: the node's clock or None);
        returns one status per fix."""
        problem = plausibility.size_problem(len(fixes), self.tolerances.max_array_length, "landmark observations")
        if problem is None and now_s is not None and np.isfinite(t_s):
            problem = plausibility.stamp_problem(t_s, now_s, self.tolerances)
        if problem is not None:
            self._implausible("landmark", problem)
            return ["rejected_" + problem[0]] * len(fixes)
        if frame_id != self.params.map_frame:
            self.extra_counters["landmark_" + REJECTED_MALFORMED] += len(fixes)
            return [REJECTED_MALFORMED] * len(fixes)
        return [self._on_fix(t_s, fix) for fix in fixes]

    def _on_fix(self, t_s, fix):
        if self.landmark_ids is not None and fix.landmark_id not in self.landmark_ids:
            self.extra_counters["landmark_" + REJECTED_UNKNOWN_ID] += 1
            return REJECTED_UNKNOWN_ID
        if len(fix.covariance) != 9 or len(fix.pose) != 3:
            self.extra_counters["landmark_" + REJECTED_MALFORMED] += 1
            return REJECTED_MALFORMED
        covariance = np.asarray(fix.covariance, dtype=float).reshape(3, 3) * self.params.landmark_covariance_scale
        if self.params.landmark_covariance == "param":
            covariance = None
        if not self.localizer.initialised and self.params.init_from == "landmark":
            return self._init_from_fix(t_s, fix, covariance)
        return self.localizer.add_landmark(t_s, fix.pose, covariance, fix.landmark_id)

    def _init_from_fix(self, t_s, fix, covariance):
        R = self.localizer.R_landmark_param if covariance is None else covariance
        if not (np.all(np.isfinite(fix.pose)) and np.isfinite(t_s)):
            self.localizer.counters["landmark_" + ekf_filter.REJECTED_NONFINITE] += 1
            return ekf_filter.REJECTED_NONFINITE
        if not is_spd(R):
            self.localizer.counters["landmark_" + ekf_filter.REJECTED_COVARIANCE] += 1
            return ekf_filter.REJECTED_COVARIANCE
        self.localizer.reset(t_s, fix.pose, R)
        self.localizer.counters["landmark_" + ekf_filter.ACCEPTED] += 1
        return ekf_filter.ACCEPTED

    def on_set_pose(self, t_s, position, quaternion, covariance3, now_s=None):
        """Re-initialise the filter (set_pose) at ``position`` (x, y) m heading the yaw of ``quaternion``
        (x, y, z, w); t_s None or <= 0 means 'at the newest data'; ``now_s``: the node's clock (a stamp
        beyond the stamp window is refused: a reset stamped ahead would make every later tick too old).
        Returns None when accepted, else why not."""
        if t_s is not None and t_s > 0.0 and now_s is not None and np.isfinite(t_s):
            detail = self._implausible("set_pose", plausibility.stamp_problem(t_s, now_s, self.tolerances))
            if detail is not None:
                self.extra_counters["set_pose_rejected"] += 1
                return detail
        if t_s is None or t_s <= 0.0:
            t_s = self.localizer.time_s if self.localizer.initialised else self.odom_time_s
        why = self._set_pose_problem(t_s, position, quaternion, covariance3)
        self.extra_counters["set_pose_accepted" if why is None else "set_pose_rejected"] += 1
        if why is None:
            pose = (float(position[0]), float(position[1]), yaw_from_quaternion(*quaternion))
            self.localizer.reset(t_s, pose, np.asarray(covariance3, dtype=float))
        return why

    def _set_pose_problem(self, t_s, position, quaternion, covariance3):
        if not (t_s is not None and np.isfinite(t_s) and np.all(np.isfinite(position))
                and np.all(np.isfinite(quaternion))):
            return "not finite, or no data yet to stamp it at"
        if not is_spd(covariance3):
            return "covariance not positive definite"
        problem = plausibility.quaternion_problem(*quaternion, self.tolerances)
        if problem is None and self.bounds is not None:
            problem = plausibility.position_problem(position[0], position[1], self.bounds)
        return self._implausible("set_pose", problem)

    # ------------------------------------------------------------------ output

    def output(self) -> Optional[Output]:
        """The estimate at the newest encoder stamp, or None before initialisation / the first interval."""
        if not self.localizer.initialised or self.odom_time_s is None:
            return None
        t_s = max(self.odom_time_s, self.localizer.time_s)
        _, x, P = self.localizer.estimate(t_s)
        map_to_odom = compose2d(pose_of(x), inverse2d(self.odom_pose))
        return Output(t_s, x, P, self.odom_pose, map_to_odom)
