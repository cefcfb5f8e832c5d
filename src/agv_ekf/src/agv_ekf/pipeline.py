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

Sources: wheel_ticks from a publisher that is not one of ``wheel_ticks_sources`` (the caller ids
the node passes; empty: any) are refused (``ticks_rejected_wrong_source``), landmark fixes of one
outside ``landmarks_sources`` too (``landmark_rejected_wrong_source``: forged fixes of two
landmarks that agree would otherwise outvote the filter through the lock-out recovery). Ticks and servo
readings stamped ahead of the node's clock beyond the future tolerance but within ``future_hold_s``
are held and processed when the clock reaches them (``plausibility.FutureHold``); ``due(now_s)``
releases them (the node calls it on a timer).

Servo confirmation (``recovery.ServoConfirmation``): ``on_joint_state`` records the platform
angle; readings of a publisher outside ``joint_states_sources`` are counted
(``joint_states_rejected_wrong_source``) and void the confirmation around them. Each landmark fix
is marked servo-confirmed (the lock-out recovery may then use one landmark) only when
``recovery_servo_confirmed`` is on and the joint_states sources are known (non-empty).
"""
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from agv_common import plausibility
from agv_common.transforms import compose2d, inverse2d, yaw_from_quaternion
from agv_ekf import encoders, filter as ekf_filter, recovery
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

    def __init__(self, params, drive, initial_pose=None, landmark_ids=None, bounds=None, wheel_ticks_sources=(),
                 joint_states_sources=(), landmarks_sources=(), map_frame="map"):
        """``bounds``: agv_common.plausibility.Bounds of this robot (None: no arena check, default tolerances);
        ``*_sources``: absolute node names allowed to publish them (empty: any); ``map_frame``: the frame
        landmark fixes must be in."""
        if params.init_from == "scenario" and initial_pose is None:
            raise ValueError("init_from: scenario needs the robot's initial_pose from /scenario")
        self.params = params
        self.map_frame = map_frame
        self.initial_pose = initial_pose
        self.landmark_ids = None if landmark_ids is None else frozenset(landmark_ids)
        self.drive = drive
        self.bounds = bounds
        self.tolerances = bounds.tolerances if bounds is not None else plausibility.Tolerances()
        self.wheel_ticks_sources = frozenset(wheel_ticks_sources)
        self.joint_states_sources = frozenset(joint_states_sources)
        self.landmarks_sources = frozenset(landmarks_sources)
        self.extra_counters = {"landmark_" + REJECTED_UNKNOWN_ID: 0, "landmark_" + REJECTED_MALFORMED: 0,
                               "set_pose_accepted": 0, "set_pose_rejected": 0, "time_jumps": 0,
                               "ticks_held": 0, "joint_states_accepted": 0, "landmark_servo_confirmed": 0}
        for what, reasons in (("ticks", (plausibility.STAMP_FUTURE, plausibility.STAMP_OLD, plausibility.WRONG_SOURCE,
                                         plausibility.TOO_LARGE)),
                              ("joint_states", (plausibility.STAMP_FUTURE, plausibility.STAMP_OLD,
                                                plausibility.WRONG_SOURCE, plausibility.OUTSIDE_SERVO_RANGE,
                                                plausibility.TOO_LARGE)),
                              ("landmark", (plausibility.STAMP_FUTURE, plausibility.STAMP_OLD, plausibility.TOO_LARGE,
                                            plausibility.WRONG_SOURCE)),
                              ("set_pose", (plausibility.OUTSIDE_ARENA, plausibility.BAD_QUATERNION,
                                            plausibility.STAMP_FUTURE, plausibility.STAMP_OLD))):
            self.extra_counters.update({"%s_rejected_%s" % (what, r): 0 for r in reasons})
        self._start()

    def _start(self):
        self.ticks = encoders.TickConverter(self.drive, self.params.tick_jump_margin, self.params.tick_jump_slack_ticks,
                                            self.params.tick_stamp_jitter_s)
        self.localizer = Localizer(self.params)
        self.odom_pose = (0.0, 0.0, 0.0)
        self.odom_time_s = None
        self.tick_hold = plausibility.FutureHold(self.tolerances)
        self.servo = recovery.ServoConfirmation(self.params.servo_confirm_window_s,
                                                self.params.servo_confirm_tolerance_rad, self.params.history_s)

    def retune(self, params):
        """New parameters (agv_ekf.params.retune: only tunable keys differ) from the next reading on; the
        state, its covariance, the history and the counters are kept."""
        self.params = self.localizer.params = params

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

    def on_ticks(self, t_s, left, right, now_s=None, caller=None):
        """One wheel_ticks reading (``now_s``: the node's clock, None: no stamp check; ``caller``: its
        publisher). Held readings the clock has passed are processed first (``due``). Returns the
        TickResult of this reading: status encoders.OK means a new output, encoders.HELD that it waits
        for the clock (module doc)."""
        detail = self._implausible("ticks", plausibility.source_problem(caller, self.wheel_ticks_sources))
        if detail is not None:
            return encoders.TickResult(encoders.IMPLAUSIBLE, detail=detail)
        if now_s is None or not np.isfinite(t_s):
            return self._tick(t_s, left, right)
        self.due(now_s)
        if now_s - t_s > self.tolerances.max_age_s:
            detail = self._implausible("ticks", plausibility.stamp_problem(t_s, now_s, self.tolerances))
            return encoders.TickResult(encoders.IMPLAUSIBLE, detail=detail)
        now_reading, problem = self.tick_hold.offer(t_s, now_s, (t_s, left, right))
        if problem is not None:
            return encoders.TickResult(encoders.IMPLAUSIBLE, detail=self._implausible("ticks", problem))
        if not now_reading:
            self.extra_counters["ticks_held"] += 1
            return encoders.TickResult(encoders.HELD, detail="stamp %.3f is %.3f s ahead of the clock" % (
                t_s, t_s - now_s))
        return self._tick(t_s, left, right)

    def due(self, now_s):
        """Process the held readings the clock ``now_s`` has passed; True when one gave a new output."""
        return any([self._tick(*reading).status == encoders.OK for reading in self.tick_hold.due(now_s)])

    def on_joint_state(self, t_s, angle_rad, now_s=None, caller=None):
        """One platform/joint_states reading (servo feedback) for the servo confirmation; None when
        recorded, else why not (a foreign publisher's reading is recorded as untrusted and refused)."""
        trusted = not self.joint_states_sources or caller in self.joint_states_sources
        problem = plausibility.source_problem(caller, self.joint_states_sources)
        if problem is None and self.bounds is not None:
            problem = plausibility.platform_angle_problem(angle_rad, self.bounds)
        if problem is None and now_s is not None:
            ahead = t_s - now_s
            if ahead > self.tolerances.future_hold_s or -ahead > self.tolerances.max_age_s:
                problem = plausibility.stamp_problem(t_s, now_s, self.tolerances)
        self.servo.add(t_s, angle_rad, trusted and problem is None)
        if problem is None:
            self.extra_counters["joint_states_accepted"] += 1
        return self._implausible("joint_states", problem)

    def servo_confirmed(self, t_s):
        """Whether the platform angle at ``t_s`` is confirmed by the servo feedback (module doc)."""
        return bool(self.params.recovery_servo_confirmed and self.joint_states_sources
                    and self.servo.confirmed(t_s))

    def _tick(self, t_s, left, right):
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

    def on_landmarks(self, t_s, fixes, frame_id, now_s=None, caller=None):
        """All fixes of one image (stamp ``t_s``, frame ``frame_id``, ``now_s``: the node's clock or None,
        ``caller``: the publisher); returns one status per fix."""
        problem = plausibility.source_problem(caller, self.landmarks_sources)
        if problem is None:
            problem = plausibility.size_problem(len(fixes), self.tolerances.max_array_length, "landmark observations")
        if problem is None and now_s is not None and np.isfinite(t_s):
            problem = plausibility.stamp_problem(t_s, now_s, self.tolerances)
        if problem is not None:
            self._implausible("landmark", problem)
            return ["rejected_" + problem[0]] * len(fixes)
        if frame_id != self.map_frame:
            self.extra_counters["landmark_" + REJECTED_MALFORMED] += len(fixes)
            return [REJECTED_MALFORMED] * len(fixes)
        confirmed = self.servo_confirmed(t_s)
        if confirmed:
            self.extra_counters["landmark_servo_confirmed"] += len(fixes)
        return [self._on_fix(t_s, fix, confirmed) for fix in fixes]

    def _on_fix(self, t_s, fix, servo_confirmed=False):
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
        return self.localizer.add_landmark(t_s, fix.pose, covariance, fix.landmark_id, servo_confirmed)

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
