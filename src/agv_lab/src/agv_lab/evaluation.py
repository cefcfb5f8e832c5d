"""Metrics of one recorded run (SPEC Sec. 12), computed from plain time series (no ROS).

A run is a ``RunData``: per robot, time-stamped arrays of the ground truth (OptiTrack or the
simulator), the EKF estimate, the virtual robot, the controller's state and the detection counts.
``agv_lab.bag_io`` fills it from a rosbag; tests fill it with synthetic numbers.
Times are seconds (float), positions m, headings rad.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, List, Optional, Tuple

import numpy as np

from agv_common.angles import angle_diff, wrap_angle


@dataclass
class PoseSeries:
    """Poses over time: t (s), x, y (m), theta (rad); arrays of equal length, t increasing."""
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray

    @staticmethod
    def from_rows(rows):
        """From an iterable of (t, x, y, theta); sorted by t, duplicates of t dropped."""
        a = np.asarray(list(rows), dtype=float).reshape(-1, 4)
        a = a[np.argsort(a[:, 0], kind="stable")]
        if len(a):
            keep = np.concatenate([[True], np.diff(a[:, 0]) > 0.0])
            a = a[keep & np.all(np.isfinite(a), axis=1)]
        return PoseSeries(a[:, 0], a[:, 1], a[:, 2], a[:, 3])

    def __len__(self):
        return len(self.t)

    def window(self, t0, t1):
        """The samples with t0 <= t <= t1."""
        m = (self.t >= t0) & (self.t <= t1)
        return PoseSeries(self.t[m], self.x[m], self.y[m], self.theta[m])

    def at(self, t_query):
        """Linear interpolation at times ``t_query`` (heading interpolated unwrapped, then wrapped).

        Returns (x, y, theta) arrays; NaN outside [t[0], t[-1]].
        """
        tq = np.asarray(t_query, dtype=float)
        if len(self) == 0:
            nan = np.full(tq.shape, np.nan)
            return nan, nan.copy(), nan.copy()
        inside = (tq >= self.t[0]) & (tq <= self.t[-1])
        x = np.where(inside, np.interp(tq, self.t, self.x), np.nan)
        y = np.where(inside, np.interp(tq, self.t, self.y), np.nan)
        th = np.where(inside, wrap_angle(np.interp(tq, self.t, np.unwrap(self.theta))), np.nan)
        return x, y, th


@dataclass
class Series:
    """Named scalar channels over time (e.g. the ControlState fields): t (s) and {name: array}."""
    t: np.ndarray
    values: Dict[str, np.ndarray]

    @staticmethod
    def from_rows(names, rows):
        a = np.asarray(list(rows), dtype=float).reshape(-1, len(names) + 1)
        a = a[np.argsort(a[:, 0], kind="stable")]
        return Series(a[:, 0], {n: a[:, i + 1] for i, n in enumerate(names)})

    def __len__(self):
        return len(self.t)


@dataclass
class Frames:
    """One entry per camera image (an aruco/landmarks or aruco/devices message, empty ones included):
    t (s, the image stamp, increasing) and the ids seen in that image (landmark or robot ids)."""
    t: np.ndarray
    ids: List[FrozenSet[int]]

    @staticmethod
    def from_rows(rows):
        """From an iterable of (t, iterable of ids); sorted by t, non-finite stamps dropped."""
        rows = sorted(((float(t), frozenset(int(i) for i in ids)) for t, ids in rows if math.isfinite(t)),
                      key=lambda r: r[0])
        return Frames(np.array([r[0] for r in rows], dtype=float), [r[1] for r in rows])

    def __len__(self):
        return len(self.t)


def _no_frames():
    return Frames(np.zeros(0), [])


@dataclass
class RobotRun:
    """Everything recorded about one robot. Detection series: t (s) and a count per message.

    bt_active: the behaviour tree's ``bt/active`` messages as (t, action name), in time order.
    bt_targets: its ``bt/tracked_robot`` messages as (t, robot id; -1 none), in time order (empty in bags
    of trees that did not publish it: the tracked robot is then reconstructed).
    """
    robot_id: int
    moving: bool
    truth: PoseSeries
    ekf: PoseSeries
    virtual: PoseSeries
    control: Series
    landmarks_seen: Series        # channel "id": one row per diamond observation (landmark id)
    devices_seen: Series          # channel "id": one row per detected device (its robot id)
    landmark_frames: Frames = field(default_factory=_no_frames)
    device_frames: Frames = field(default_factory=_no_frames)
    bt_active: List[Tuple[float, str]] = field(default_factory=list)
    bt_targets: List[Tuple[float, int]] = field(default_factory=list)


@dataclass
class RunData:
    scenario: str
    start_time_s: float           # the experiment start signal (virtual robots leave)
    end_time_s: float             # end of the evaluated window
    robots: Dict[int, RobotRun]
    sim_contact_count: Optional[int] = None   # the simulator's own count, when recorded


@dataclass(frozen=True)
class PerceptionParams:
    """How the behaviour tree's phases are judged (issue 7; SPEC Sec. 11), from config/evaluation.yaml.

    landmarks, tracking, straight: the ``bt/active`` names of the three actions (agv_bt's behaviours).
    settle_s: frames in the first settle_s of a phase are not counted (the platform is still turning), s.
    memory_s: a robot seen within this long before a tracking phase starts is a candidate target
    (agv_bt's ``detection_memory_s``), s.
    policy: agv_bt's ``target_policy``: closest (the tracked robot is the closest candidate) or risk
    (agv_bt's risk score, not recorded: the tracked robot is the one detected in most of the phase's images;
    a tie: the closest rule among the tied robots; none: the closest rule).
    """
    landmarks: str
    tracking: str
    straight: str
    settle_s: float
    memory_s: float
    policy: str = "closest"

    def __post_init__(self):
        for name in ("landmarks", "tracking", "straight"):
            if not getattr(self, name):
                raise ValueError("perception parameter '%s' must be a non-empty action name" % name)
        if not (math.isfinite(self.settle_s) and self.settle_s >= 0.0):
            raise ValueError("perception parameter 'settle_s' must be >= 0, got %r" % self.settle_s)
        if not (math.isfinite(self.memory_s) and self.memory_s > 0.0):
            raise ValueError("perception parameter 'memory_s' must be > 0, got %r" % self.memory_s)
        if self.policy not in ("closest", "risk"):
            raise ValueError("perception parameter 'policy' must be closest or risk, got %r" % (self.policy,))


@dataclass(frozen=True)
class EncounterParams:
    """Who saw whom before an encounter (issue 22): two moving robots meet when their true centre distance
    first falls below ``R_m`` (the APF's R); each must have detected the other within ``memory_s`` (the
    controller's obstacle memory) before that moment, or it met a robot it did not know of."""
    R_m: float
    memory_s: float


@dataclass(frozen=True)
class StallParams:
    """When a moving robot is stalled (issue 14): over any window of ``window_s`` it moved less than
    ``min_motion_m`` (net displacement of its true position) while its virtual robot was more than
    ``leader_distance_m`` away at the window's end. config/evaluation.yaml's ``stall`` section."""
    window_s: float
    min_motion_m: float
    leader_distance_m: float

    def __post_init__(self):
        for name in ("window_s", "min_motion_m", "leader_distance_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError("stall parameter '%s' must be > 0, got %r" % (name, value))


@dataclass(frozen=True)
class LeaderEndParams:
    """When the virtual robot counts as still on its way at the end of a run (the final tracking error's
    check then says so): mean speed above ``min_speed_m_s`` over the run's last ``window_s``."""
    window_s: float
    min_speed_m_s: float

    def __post_init__(self):
        if not (math.isfinite(self.window_s) and self.window_s > 0.0):
            raise ValueError("leader_end.window_s must be > 0, got %r" % (self.window_s,))
        if not (math.isfinite(self.min_speed_m_s) and self.min_speed_m_s >= 0.0):
            raise ValueError("leader_end.min_speed_m_s must be >= 0, got %r" % (self.min_speed_m_s,))


@dataclass(frozen=True)
class EvalParams:
    """Thresholds of the evaluation, from the robot and scenario files (no defaults in code).

    body_radius_m: footprint radius; two robots touch when their centres are closer than twice it.
    sample_dt_s: grid step for pairwise distances.
    perception: how the BT phases are judged; None leaves the phase metrics out.
    stall: when a moving robot counts as stalled (StallParams).
    leader_end: when a virtual robot counts as still moving at the end (LeaderEndParams).
    """
    body_radius_m: float
    sample_dt_s: float
    perception: Optional[PerceptionParams] = None
    encounters: Optional[EncounterParams] = None
    stall: Optional[StallParams] = None           # None leaves stall_s out
    leader_end: Optional[LeaderEndParams] = None  # None leaves leader_final_speed_m_s, leader_ended out

    def __post_init__(self):
        for name in ("body_radius_m", "sample_dt_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError("evaluation parameter '%s' must be > 0, got %r" % (name, value))


def _rms(a):
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(math.sqrt(np.mean(a * a))) if len(a) else float("nan")


def _max(a):
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(np.max(a)) if len(a) else float("nan")


def ekf_errors(truth, ekf):
    """Position error |p_ekf - p_true| (m) and heading error (rad) at the EKF's stamps.

    The ground truth is interpolated to each EKF stamp; stamps outside the truth's span are dropped.
    Returns (t, e_xy, e_theta).
    """
    x, y, th = truth.at(ekf.t)
    ok = np.isfinite(x)
    e_xy = np.hypot(ekf.x[ok] - x[ok], ekf.y[ok] - y[ok])
    e_th = angle_diff(ekf.theta[ok], th[ok])
    return ekf.t[ok], e_xy, np.asarray(e_th, dtype=float)


def tracking_errors(truth, virtual):
    """Distance (m) from the true robot position to its virtual robot, at the virtual robot's stamps.

    Returns (t, e) with e = |p_virtual - p_true| (SPEC Eq. 54, position part, measured truly).
    """
    x, y, _ = truth.at(virtual.t)
    ok = np.isfinite(x)
    return virtual.t[ok], np.hypot(virtual.x[ok] - x[ok], virtual.y[ok] - y[ok])


def leader_final_speed(virtual, window_s):
    """The virtual robot's mean speed (m/s) over the last ``window_s`` of the run (NaN: fewer than two
    samples there): above 0, the run ended before the leader did (it yielded and is still on its way), and
    the final tracking error measures a robot behind a moving leader, not one at its goal."""
    if len(virtual) < 2:
        return float("nan")
    last = virtual.window(float(virtual.t[-1]) - window_s, float(virtual.t[-1]))
    if len(last) < 2 or last.t[-1] <= last.t[0]:
        return float("nan")
    path = np.sum(np.hypot(np.diff(last.x), np.diff(last.y)))
    return float(path / (last.t[-1] - last.t[0]))


def pairwise_distance(a, b, t0, t1, dt):
    """Centre distance (m) of two robots' true paths on a grid of step dt over [t0, t1].

    A robot with a single truth sample (a static robot) is taken as standing there.
    Returns (t, d); samples where either truth is undefined are dropped.
    """
    t = np.arange(t0, t1 + 0.5 * dt, dt)
    xa, ya = _positions(a, t)
    xb, yb = _positions(b, t)
    d = np.hypot(xa - xb, ya - yb)
    ok = np.isfinite(d)
    return t[ok], d[ok]


def _positions(series, t):
    if len(series) == 1:
        return np.full(t.shape, series.x[0]), np.full(t.shape, series.y[0])
    x, y, _ = series.at(t)
    return x, y


def stall_intervals(truth, virtual, t0, t1, stall, dt):
    """The time intervals [(a, b)] (s) in [t0, t1] during which a moving robot was stalled (StallParams):
    the union of every window [t - window_s, t] on a grid of step dt in which its true position moved
    less than min_motion_m net while its virtual robot was farther than leader_distance_m at t."""
    t = np.arange(t0, t1 + 0.5 * dt, dt)
    n = int(round(stall.window_s / dt))
    if len(t) <= n:
        return []
    x, y = _positions(truth, t)
    vx, vy, _ = virtual.at(t)
    with np.errstate(invalid="ignore"):
        moved = np.hypot(x[n:] - x[:-n], y[n:] - y[:-n])
        lag = np.hypot(vx[n:] - x[n:], vy[n:] - y[n:])
        stalled = (moved < stall.min_motion_m) & (lag > stall.leader_distance_m)    # NaN: not stalled
    intervals = []
    for k in np.nonzero(stalled)[0]:
        a, b = float(t[k]), float(t[k + n])
        if intervals and a <= intervals[-1][1]:
            intervals[-1] = (intervals[-1][0], b)
        else:
            intervals.append((a, b))
    return intervals


def count_contacts(d, contact_distance_m):
    """Number of contact events: entries of the distance signal into d < contact_distance_m."""
    inside = np.asarray(d) < contact_distance_m
    if not len(inside):
        return 0
    return int(inside[0]) + int(np.count_nonzero(inside[1:] & ~inside[:-1]))


def robot_metrics(run, robot, params):
    """The metrics of one robot (keys of metrics.json), over the experiment [start, end]."""
    t0, t1 = run.start_time_s, run.end_time_s
    _, e_xy, e_th = ekf_errors(robot.truth.window(t0, t1), robot.ekf.window(t0, t1))
    m = {"moving": bool(robot.moving),
         "ekf_rmse_xy_m": _rms(e_xy), "ekf_max_xy_m": _max(e_xy),
         "ekf_rmse_theta_deg": math.degrees(_rms(e_th)) if len(e_th) else float("nan"),
         "ekf_max_theta_deg": math.degrees(_max(np.abs(e_th))) if len(e_th) else float("nan"),
         "ekf_samples": int(len(e_xy))}
    if robot.moving:
        _, e_tr = tracking_errors(robot.truth, robot.virtual.window(t0, t1))
        m["track_rmse_m"] = _rms(e_tr)
        m["track_final_m"] = float(e_tr[-1]) if len(e_tr) else float("nan")
        m["track_max_m"] = _max(e_tr)
        if params.leader_end is not None:
            speed = leader_final_speed(robot.virtual.window(t0, t1), params.leader_end.window_s)
            m["leader_final_speed_m_s"] = speed
            m["leader_ended"] = None if not math.isfinite(speed) else bool(speed <= params.leader_end.min_speed_m_s)
        if params.stall is not None:
            intervals = stall_intervals(robot.truth, robot.virtual, t0, t1, params.stall, params.sample_dt_s)
            m["stall_s"] = float(sum(b - a for a, b in intervals))
            m["stall_intervals_s"] = [[a - t0, b - t0] for a, b in intervals]    # from the start signal
    m.update(_proximity(run, robot, params))
    m["landmark_detections"] = _count_in(robot.landmarks_seen.t, t0, t1)
    m["robot_detections"] = _count_in(robot.devices_seen.t, t0, t1)
    if params.perception is not None:
        m.update(perception_metrics(run, robot, params.perception))
    if params.encounters is not None and robot.moving:
        m["seen_before_R_s"] = encounter_metrics(run, robot, params.encounters, params.sample_dt_s)
    return m


def encounter_metrics(run, robot, enc, dt):
    """robotJ -> s between this robot's last detection of moving robot J and their first approach within R
    (None: not detected in the ``memory_s`` before it), for every moving J that came within R."""
    out = {}
    for other_id, other in sorted(run.robots.items()):
        if other_id == robot.robot_id or not other.moving:
            continue
        t, d = pairwise_distance(robot.truth, other.truth, run.start_time_s, run.end_time_s, dt)
        inside = np.flatnonzero(d < enc.R_m)
        if not len(inside):
            continue
        t_R = float(t[inside[0]])
        seen = [ts for ts, ids in zip(robot.device_frames.t, robot.device_frames.ids)
                if other_id in ids and t_R - enc.memory_s <= ts <= t_R]
        out["robot%d" % other_id] = t_R - max(seen) if seen else None
    return out


def _count_in(t, t0, t1):
    t = np.asarray(t, dtype=float)
    return int(np.count_nonzero((t >= t0) & (t <= t1)))


@dataclass(frozen=True)
class Phase:
    """One run of a BT action: its name and [t0, t1) in s."""
    name: str
    t0: float
    t1: float


def bt_phases(changes, t_end):
    """Phases of the behaviour tree from its ``bt/active`` messages (t, name): each lasts until the next
    change, the last one until t_end. A repeated name (a respawned node latching again) continues the phase."""
    phases = []
    for t, name in sorted(changes, key=lambda c: c[0]):
        if phases and phases[-1][0] == name:
            continue
        phases.append([name, float(t)])
    return [Phase(name, t0, phases[i + 1][1] if i + 1 < len(phases) else max(float(t_end), t0))
            for i, (name, t0) in enumerate(phases)]


def _position_source(robot):
    """Ground truth when recorded (evaluation only), else the robot's own EKF."""
    return robot.truth if len(robot.truth) else robot.ekf


def _seen_in(frames, t0, t1):
    """The ids detected in the images stamped t0 <= t <= t1."""
    seen = set()
    for t, ids in zip(frames.t, frames.ids):
        if t0 <= t <= t1:
            seen |= ids
    return seen


def tracked_robot(run, robot, phase, memory_s, among=None):
    """The robot a tracking phase follows, by agv_bt's rule (SPEC Sec. 11): of the robots this one detected
    within memory_s before the phase started, the closest at its start.

    The BT enters the phase only with a remembered robot, so when the bag holds no sighting before it (the
    recording started after it, e.g. in the first second of a run) the candidates are the robots detected in
    the phase (the BT turns to the remembered one and finds it); none at all: the closest of all.
    When the recording starts inside the memory window, the BT may remember robots the recording missed (a
    subscriber that connected after the first images): the robots detected in the phase are then candidates
    too.
    ``among``: only these robot ids are candidates, whenever they were seen (the robots tied as most seen in
    a risk phase).
    Returns the robot id or None (no other robot with a known position).
    """
    me_x, me_y = _positions(_position_source(robot), np.array([phase.t0]))
    frames = robot.device_frames
    seen = _seen_in(frames, phase.t0 - memory_s, phase.t0)
    window_incomplete = len(frames.t) > 0 and frames.t[0] > phase.t0 - memory_s
    if not seen or window_incomplete:
        seen = seen | _seen_in(frames, phase.t0, phase.t1)
    best, best_d = None, float("inf")
    for other_id, other in sorted(run.robots.items()):
        candidate = other_id in among if among else (not seen or other_id in seen)
        if other_id == robot.robot_id or not candidate:
            continue
        x, y = _positions(_position_source(other), np.array([phase.t0]))
        d = float(np.hypot(x[0] - me_x[0], y[0] - me_y[0]))
        if math.isfinite(d) and d < best_d:
            best, best_d = other_id, d
    return best


def most_seen_robots(frames, idx):
    """The robot ids detected in most of the images ``idx`` (several on a tie; empty: nobody detected)."""
    counts = {}
    for i in idx:
        for robot_id in frames.ids[i]:
            counts[robot_id] = counts.get(robot_id, 0) + 1
    best = max(counts.values(), default=0)
    return {robot_id for robot_id, n in counts.items() if best and n == best}


def most_seen_robot(frames, idx):
    """The robot id detected in most of the images ``idx``, or None (none detected, or a tie)."""
    tied = most_seen_robots(frames, idx)
    return next(iter(tied)) if len(tied) == 1 else None


def _phase_frames(frames, phase, t0, t1, settle_s):
    """Indices of the frames of a phase inside the window [t0, t1], after the phase's first settle_s."""
    lo, hi = max(phase.t0 + settle_s, t0), min(phase.t1, t1)
    return [i for i, t in enumerate(frames.t) if lo <= t < hi]


TARGET_PUBLISH_SLACK_S = 0.1   # bt/tracked_robot is published right after bt/active in the same tick


def target_segments(phase, changes):
    """[(Phase, robot id)] of a tracking phase split where ``bt/tracked_robot`` changed inside it (the robot
    the tree followed in each part; parts without a target, -1, are left out); [] without any message."""
    if not changes:
        return []
    def value_at(t):
        before = [rid for tc, rid in changes if tc <= t + TARGET_PUBLISH_SLACK_S]
        return before[-1] if before else -1
    cuts = [phase.t0] + [tc for tc, _ in changes if phase.t0 + TARGET_PUBLISH_SLACK_S < tc < phase.t1] + [phase.t1]
    parts = [(Phase(phase.name, a, b), value_at(a)) for a, b in zip(cuts, cuts[1:]) if b > a]
    return [(part, rid) for part, rid in parts if rid >= 0]


def perception_metrics(run, robot, perception):
    """Issue 7 in the run: landmark detections during the landmark phases, detections of the tracked
    (closest) robot during the tracking phases, over the evaluated window.

    Keys: ``landmark_phases``, ``tracking_phases``, ``straight_phases`` (phases overlapping the window),
    ``landmark_phase_frames`` and ``landmark_phase_fix_fraction`` (fraction of those images with >= 1 diamond
    observation), ``tracking_phase_frames`` and ``tracking_target_fraction`` (fraction of those images in which
    the tracked robot is detected), ``tracked_robots`` (the target of each tracking phase),
    ``phase_time_share`` (bt/active name -> share of the window spent in it; issue 22: time on robots vs
    landmarks vs the search). NaN: no frame.
    """
    t0, t1 = run.start_time_s, run.end_time_s
    phases = [p for p in bt_phases(robot.bt_active, t1) if p.t1 > t0 and p.t0 < t1]
    m = {"landmark_phases": sum(p.name == perception.landmarks for p in phases),
         "tracking_phases": sum(p.name == perception.tracking for p in phases),
         "straight_phases": sum(p.name == perception.straight for p in phases)}
    fixes, n_lm = 0, 0
    for p in (p for p in phases if p.name == perception.landmarks):
        idx = _phase_frames(robot.landmark_frames, p, t0, t1, perception.settle_s)
        n_lm += len(idx)
        fixes += sum(1 for i in idx if robot.landmark_frames.ids[i])
    hits, n_tr, targets = 0, 0, []
    for p in (p for p in phases if p.name == perception.tracking):
        parts = target_segments(p, robot.bt_targets)
        if parts:           # the tree said whom it followed (a risk tree may switch within a phase)
            for part, target in parts:
                idx = _phase_frames(robot.device_frames, part, t0, t1, perception.settle_s)
                targets.append(target)
                n_tr += len(idx)
                hits += sum(1 for i in idx if target in robot.device_frames.ids[i])
            continue
        idx = _phase_frames(robot.device_frames, p, t0, t1, perception.settle_s)
        tied = most_seen_robots(robot.device_frames, idx) if perception.policy == "risk" else set()
        # a tie (two robots in every image: one behind the other, seen together) is broken among the tied
        # robots by the closest rule; any of them gives the same share
        target = next(iter(tied)) if len(tied) == 1 else None
        if target is None:
            target = tracked_robot(run, robot, p, perception.memory_s, among=tied or None)
        targets.append(target)
        n_tr += len(idx)
        hits += sum(1 for i in idx if target in robot.device_frames.ids[i])
    m.update({"landmark_phase_frames": n_lm, "landmark_phase_fix_fraction": fixes / n_lm if n_lm else float("nan"),
              "tracking_phase_frames": n_tr, "tracking_target_fraction": hits / n_tr if n_tr else float("nan"),
              "tracked_robots": targets})
    share = {}
    for p in phases:
        share[p.name] = share.get(p.name, 0.0) + max(0.0, min(p.t1, t1) - max(p.t0, t0))
    m["phase_time_share"] = {name: v / (t1 - t0) for name, v in share.items()} if t1 > t0 else {}
    return m


def _proximity(run, robot, params):
    """Minimum centre distance to every other robot (m) and the number of contacts."""
    t0, t1 = run.start_time_s, run.end_time_s
    per_robot, contacts, overall = {}, 0, float("inf")
    for other_id, other in sorted(run.robots.items()):
        if other_id == robot.robot_id:
            continue
        _, d = pairwise_distance(robot.truth, other.truth, t0, t1, params.sample_dt_s)
        if not len(d):
            continue
        per_robot["robot%d" % other_id] = float(np.min(d))
        overall = min(overall, float(np.min(d)))
        contacts += count_contacts(d, 2.0 * params.body_radius_m)
    return {"min_distance_m": overall if per_robot else float("nan"),
            "min_distance_to_m": per_robot, "contacts": int(contacts)}


def evaluate(run, params, real_time_factor=None, extra=None):
    """metrics.json of a run: scenario, duration, real-time factor and per-robot metrics."""
    out = {"scenario": run.scenario,
           "duration_s": float(run.end_time_s - run.start_time_s),
           "real_time_factor": float(real_time_factor) if real_time_factor is not None else float("nan"),
           "robots": {"robot%d" % rid: robot_metrics(run, r, params) for rid, r in sorted(run.robots.items())}}
    if run.sim_contact_count is not None:
        out["sim_contact_count"] = int(run.sim_contact_count)
    if extra:
        out.update(extra)
    return out


def check_done_criteria(metrics, bounds):
    """The issues' acceptance checks on metrics.json; returns a list of (name, ok, text).

    bounds: {"ekf_rmse_xy_m": max, "track_final_m": max, "min_distance_m": min} (issue 8, moving robots; the
    distance only when there is another robot), optionally "stall_s": max (issue 14, moving robots: 0) and
    "landmark_phase_fix_fraction", "tracking_target_fraction" (issue 7, minima, every robot with such phases in
    its metrics; NaN never passes).
    """
    checks = []
    for name, m in sorted(metrics["robots"].items()):
        checks += _perception_checks(name, m, bounds)
        if not m["moving"]:
            continue
        checks.append((name + " EKF RMSE", m["ekf_rmse_xy_m"] <= bounds["ekf_rmse_xy_m"],
                       "%.3f m <= %.3f m" % (m["ekf_rmse_xy_m"], bounds["ekf_rmse_xy_m"])))
        moving_leader = m.get("leader_ended") is False
        checks.append((name + " final tracking error", m["track_final_m"] <= bounds["track_final_m"],
                       "%.3f m <= %.3f m%s" % (m["track_final_m"], bounds["track_final_m"], (
                           " (its virtual robot still moving at %.3f m/s at the end: the run ended before the "
                           "leader, which had yielded)" % m["leader_final_speed_m_s"]) if moving_leader else "")))
        checks.append((name + " contacts", m["contacts"] == 0, "%d == 0" % m["contacts"]))
        if len(metrics["robots"]) > 1:         # a lone robot has no distance to check
            checks.append((name + " min distance", m["min_distance_m"] >= bounds["min_distance_m"],
                           "%.3f m >= %.3f m" % (m["min_distance_m"], bounds["min_distance_m"])))
        if "stall_s" in bounds and "stall_s" in m:
            checks.append((name + " stall", m["stall_s"] <= bounds["stall_s"],
                           "%.1f s == %g s" % (m["stall_s"], bounds["stall_s"])))
        for other, lead in sorted(m.get("seen_before_R_s", {}).items()):
            checks.append(("%s saw %s before R" % (name, other), lead is not None,
                           "not detected before they came within R" if lead is None
                           else "last detected %.1f s before" % lead))
    return checks


def _perception_checks(name, m, bounds):
    checks = []
    for key, phases, label in (("landmark_phase_fix_fraction", "landmark_phases", " landmark phase fixes"),
                               ("tracking_target_fraction", "tracking_phases", " tracked robot kept")):
        if key not in bounds or phases not in m or (key == "tracking_target_fraction" and not m[phases]):
            continue
        value = m[key]
        ok = value is not None and math.isfinite(value) and value >= bounds[key]
        checks.append((name + label, ok, "%s >= %.2f" % ("-" if value is None else "%.3f" % value, bounds[key])))
    return checks


PERCEPTION_HEADER = ["robot", "landmark phases", "landmark-phase images", "with a diamond", "tracking phases",
                     "tracking-phase images", "with the tracked robot", "tracked robots", "straight phases"]


def perception_rows(metrics):
    """Rows of the issue-7 table (PERCEPTION_HEADER) for robots that have the phase metrics."""
    def frac(v):
        return "-" if v is None or not math.isfinite(v) else "%.3f" % v
    rows = []
    for name, m in sorted(metrics["robots"].items()):
        if "landmark_phases" not in m:
            continue
        rows.append([name, str(m["landmark_phases"]), str(m["landmark_phase_frames"]),
                     frac(m["landmark_phase_fix_fraction"]), str(m["tracking_phases"]), str(m["tracking_phase_frames"]),
                     frac(m["tracking_target_fraction"]),
                     " ".join("-" if t is None else str(t) for t in m["tracked_robots"]) or "-",
                     str(m["straight_phases"])])
    return rows


def summary_rows(metrics):
    """Rows (robot, moving, ekf rmse cm, ekf max cm, theta deg, track rmse cm, final cm, dmin m, contacts,
    landmark det., robot det., stall s) for the printed table and report.md."""
    rows = []
    for name, m in sorted(metrics["robots"].items()):
        def cm(key, mm=m):
            v = mm.get(key)
            return "-" if v is None or not math.isfinite(v) else "%.1f" % (100.0 * v)
        rows.append([name, "yes" if m["moving"] else "no", cm("ekf_rmse_xy_m"), cm("ekf_max_xy_m"),
                     "-" if not math.isfinite(m["ekf_rmse_theta_deg"]) else "%.2f" % m["ekf_rmse_theta_deg"],
                     cm("track_rmse_m"), cm("track_final_m"),
                     "-" if not math.isfinite(m["min_distance_m"]) else "%.3f" % m["min_distance_m"],
                     str(m["contacts"]), str(m["landmark_detections"]), str(m["robot_detections"]),
                     "%.1f" % m["stall_s"] if m.get("stall_s") is not None else "-"])
    return rows


SUMMARY_HEADER = ["robot", "moving", "EKF RMSE xy [cm]", "EKF max xy [cm]", "EKF RMSE theta [deg]",
                  "track RMSE [cm]", "track final [cm]", "min dist [m]", "contacts", "landmark det.", "robot det.",
                  "stall [s]"]


def format_table(rows, header=None, markdown=False):
    """A fixed-width text table (or a Markdown one)."""
    header = header or SUMMARY_HEADER
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])
    widths = [max(len(str(c)) for c in col) for col in zip(header, *rows)]
    fmt = "  ".join("%%-%ds" % w for w in widths)
    return "\n".join([fmt % tuple(header), fmt % tuple("-" * w for w in widths)] + [fmt % tuple(r) for r in rows])
