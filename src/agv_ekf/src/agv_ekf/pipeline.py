"""Everything ekf_node does between messages and publishers, without ROS.

Ticks become checked encoder intervals (``encoders.TickConverter``), which feed both the filter
(``filter.Localizer``) and the encoder-only dead reckoning of the odom frame. The output is the
fused pose in map, the odom pose and map->odom = fused (+) inverse(odom), so that
map->odom->base_link equals the fused pose (REP 105). Initialisation follows ``init_from``.
"""
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from agv_common.transforms import compose2d, inverse2d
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

    def __init__(self, params, drive, initial_pose=None, landmark_ids=None):
        if params.init_from == "scenario" and initial_pose is None:
            raise ValueError("init_from: scenario needs the robot's initial_pose from /scenario")
        self.params = params
        self.initial_pose = initial_pose
        self.landmark_ids = None if landmark_ids is None else frozenset(landmark_ids)
        self.drive = drive
        self.extra_counters = {"landmark_" + REJECTED_UNKNOWN_ID: 0, "landmark_" + REJECTED_MALFORMED: 0,
                               "set_pose_accepted": 0, "set_pose_rejected": 0, "time_jumps": 0}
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

    def on_ticks(self, t_s, left, right):
        """One wheel_ticks reading; returns the TickResult (status encoders.OK means a new output)."""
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

    def on_landmarks(self, t_s, fixes, frame_id):
        """All fixes of one image (stamp ``t_s``, frame ``frame_id``); returns one status per fix."""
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
        return self.localizer.add_landmark(t_s, fix.pose, covariance)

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

    def on_set_pose(self, t_s, pose, covariance3):
        """Re-initialise the filter (set_pose); t_s None or <= 0 means 'at the newest data'. Returns bool."""
        if t_s is None or t_s <= 0.0:
            t_s = self.localizer.time_s if self.localizer.initialised else self.odom_time_s
        ok = (t_s is not None and np.isfinite(t_s) and np.all(np.isfinite(pose)) and is_spd(covariance3))
        self.extra_counters["set_pose_accepted" if ok else "set_pose_rejected"] += 1
        if ok:
            self.localizer.reset(t_s, pose, np.asarray(covariance3, dtype=float))
        return bool(ok)

    # ------------------------------------------------------------------ output

    def output(self) -> Optional[Output]:
        """The estimate at the newest encoder stamp, or None before initialisation / the first interval."""
        if not self.localizer.initialised or self.odom_time_s is None:
            return None
        t_s = max(self.odom_time_s, self.localizer.time_s)
        _, x, P = self.localizer.estimate(t_s)
        map_to_odom = compose2d(pose_of(x), inverse2d(self.odom_pose))
        return Output(t_s, x, P, self.odom_pose, map_to_odom)
