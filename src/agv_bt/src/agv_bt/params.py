"""The behaviour tree's parameters (``config/bt.yaml``) as its schema (no ROS).

Each key is declared with its unit, range and default (agv_common.schema); ``BtParams.from_dict``
takes the node's private parameters (``rospy.get_param("~")``) or the parsed YAML file, keeps the
defaults of ``bt.yaml`` for missing keys and raises ``agv_common.schema.ParamError`` naming the key
(an unknown one with the nearest declared name); only the checks relating two keys are here.
"""
import math
import os
from dataclasses import dataclass, field

from agv_apf_control.robot_tracker import TrackerParams
from agv_bt.risk import RiskParams
from agv_common import schema
from agv_common.config import load_yaml
from agv_common.schema import ParamError, flag, integer, ranged

TRACKER_MIN_SIGMA_M = 0.01   # floor of a sighting's position std in the tree's tracker, m (as the control's)
INF = math.inf


def _positive(unit, doc, default):
    return ranged(unit, 0.0, INF, doc, min_open=True, default=default)


def _nonnegative(unit, doc, default):
    return ranged(unit, 0.0, INF, doc, default=default)


@dataclass(frozen=True)
class PidGains:
    """Gains of the platform PID (SPEC Sec. 8): u = kp e + ki int(e dt) + kd de/dt, e in rad."""
    # live-tunable (dynamic_reconfigure server ~pid, cfg/BtPid.cfg)
    kp: float = ranged("rad/rad", 0.0, 1.0, "PID proportional gain (> 0)", tunable=True, min_open=True, default=0.8)
    ki: float = ranged("1/s", 0.0, 10.0, "PID integral gain", tunable=True, default=1.0)
    kd: float = ranged("s", 0.0, 10.0, "PID derivative gain", tunable=True, default=0.0)
    integral_limit_rad_s: float = _positive("rad s", "anti-windup bound of the integral", 0.25)
    integral_band_rad: float = _positive("rad", "the integral runs only within this error", 0.1)
    max_dt_s: float = _positive("s", "a longer gap between detections restarts the PID", 0.5)

    @classmethod
    def from_dict(cls, d, where="~pid."):
        return schema.read(cls, d, where)


@dataclass(frozen=True)
class SearchParams:
    """The search for robots not seen yet (agv_bt.search, risk policy only; beyond the paper, issue 22)."""
    enabled: bool = flag("the search branch (risk policy)", default=True)
    sectors: int = integer("1", 4, INF, "map sectors around the robot", default=12)
    detection_range_m: float = _positive("m", "a device in view this close is detected", 2.5)
    unknown_speed_m_s: float = _positive("m/s", "assumed speed of a robot never seen", 0.1)
    dwell_s: float = _positive("s", "time in view that sweeps a sector", 0.2)
    fov_margin_rad: float = _nonnegative("rad", "view margin", 0.05)
    max_duration_s: float = _positive("s", "longest search", 3.0)

    @classmethod
    def from_dict(cls, d, where="~search."):
        return schema.read(cls, d, where)

    def coverage(self, hardware):
        """agv_bt.search.CoverageParams for ``RobotHardware`` (camera view, body radius)."""
        from agv_bt.search import CoverageParams, half_fov_rad
        return CoverageParams(self.sectors, self.detection_range_m, self.unknown_speed_m_s, self.dwell_s,
                              self.fov_margin_rad, half_fov_rad(hardware.camera), 2.0 * hardware.body_radius_m)


@dataclass(frozen=True)
class ReacquireParams:
    """The risk policy's sweep while turning back to a remembered robot out of view (agv_bt.behaviours
    ``LookTowardsClosestRobot``; beyond the paper, issue 22)."""
    n_sigma: float = _positive("1", "sweep half-width in the prediction's position stds", 2.0)
    sweep_max_rad: float = ranged("rad", 0.0, math.pi, "largest sweep half-width", default=1.0)
    sweep_rate_rad_s: float = _positive("rad/s", "platform speed of the sweep", 2.0)

    @classmethod
    def from_dict(cls, d, where="~reacquire."):
        return schema.read(cls, d, where)


#: Which remembered robot "Look towards Closest Robot" tracks: risk = the highest risk score
#: (agv_bt.risk, issue 22); closest = the paper's rule (the nearest one).
TARGET_POLICIES = ("risk", "closest")


@dataclass(frozen=True)
class BtParams:
    """Durations (s), rates (Hz) and landmark-choice limits of the perception tree (SPEC Sec. 11)."""
    tick_rate_hz: float = _positive("Hz", "tick and goal rate", 10.0)
    # live-tunable (dynamic_reconfigure server ~, cfg/Bt.cfg): the phase lengths
    landmarks_duration_s: float = ranged("s", 0.0, 120.0, "Look towards Landmarks phase (risk: longest)",
                                         tunable=True, min_open=True, default=5.0)
    straight_duration_s: float = ranged("s", 0.0, 120.0, "Look straight phase", tunable=True, min_open=True,
                                        default=5.0)
    track_duration_s: float = ranged("s", 0.0, 120.0, "Look towards Closest Robot phase", tunable=True,
                                     min_open=True, default=5.0)
    robot_lost_timeout_s: float = _positive("s", "tracked robot unseen this long: lost", 1.0)
    detection_memory_s: float = _positive("s", "a sighting makes Robot Detected this long (>= lost timeout)", 10.0)
    reacquire_timeout_s: float = _positive("s", "time to find a remembered robot again", 2.0)
    track_switching: bool = flag("risk: the tracking may switch target within a phase", default=False)
    track_switch_dwell_s: float = _positive("s", "risk: least time on a target before switching", 1.5)
    track_switch_margin_m: float = _nonnegative("m", "risk: score lead that makes the tracking switch target", 0.2)
    landmark_max_distance_m: float = _positive("m", "landmark candidates: farthest", 5.0)
    landmark_max_view_angle_rad: float = ranged("rad", 0.0, math.pi / 2.0, "landmark candidates: most oblique",
                                                min_open=True, max_open=True, default=1.05)
    servo_margin_rad: float = _nonnegative("rad", "landmark candidates: kept inside the servo range", 0.05)
    landmark_fit_margin_px: float = _nonnegative("px", "landmark candidates: the whole diamond this far inside the "
                                                 "image", 4.0)
    platform_history_s: float = _positive("s", "platform/joint_states history kept", 2.0)
    landmarks_min_duration_s: float = _positive("s", "risk: landmark phase minimum", 2.0)
    landmark_sigma_m: float = _positive("m", "risk: the fix accuracy that ends the landmark phase early", 0.01)
    landmark_on_target_rad: float = _positive("rad", "risk: on the landmark within this", 0.05)
    risk_horizon_s: float = _positive("s", "risk: look-ahead", 8.0)
    risk_step_s: float = _positive("s", "risk: look-ahead sampling", 0.5)
    risk_n_sigma: float = _positive("1", "risk: stds taken off the predicted distance", 2.0)
    risk_reach_m: float = _positive("m", "risk: score offset (R)", 1.0)
    risk_staleness_m_per_s: float = _nonnegative("m/s", "risk: staleness weight", 0.1)
    risk_yield_m: float = _positive("m", "risk: yield threshold", 0.5)
    tracker_accel_sigma_m_s2: float = _positive("m/s^2", "risk: the tree's trackers' white-noise acceleration", 0.3)
    target_policy: str = schema.choice(TARGET_POLICIES, "which remembered robot is tracked", default="risk")
    pid: PidGains = field(default_factory=PidGains)
    search: SearchParams = field(default_factory=SearchParams)
    reacquire: ReacquireParams = field(default_factory=ReacquireParams)

    @classmethod
    def from_dict(cls, d):
        """Validate a dict of the keys of ``bt.yaml``; missing keys keep their defaults."""
        p = schema.read(cls, d)
        if p.detection_memory_s < p.robot_lost_timeout_s:
            raise ParamError("parameter '~detection_memory_s' must be >= ~robot_lost_timeout_s, got %r"
                             % p.detection_memory_s)
        if p.target_policy == "risk" and p.landmarks_min_duration_s > p.landmarks_duration_s:
            raise ParamError("parameter '~landmarks_min_duration_s' must be <= ~landmarks_duration_s (risk), got %r"
                             % p.landmarks_min_duration_s)
        return p

    @property
    def searching(self):
        """The tree has the search branch: risk policy with ``search.enabled``."""
        return self.target_policy == "risk" and self.search.enabled

    @property
    def risk(self):
        """The agv_bt.risk.RiskParams of these parameters."""
        return RiskParams(self.risk_horizon_s, self.risk_step_s, self.risk_n_sigma, self.risk_reach_m,
                          self.risk_staleness_m_per_s)

    def tracker(self, hardware):
        """agv_apf_control TrackerParams of the tree's own tracker (speed bound: the drive's max_v)."""
        return TrackerParams(self.tracker_accel_sigma_m_s2, hardware.drive.max_v_m_s, self.detection_memory_s,
                             self.risk_n_sigma, math.inf, TRACKER_MIN_SIGMA_M)

    @property
    def tick_period_s(self):
        return 1.0 / self.tick_rate_hz


#: dynamic_reconfigure servers of bt_node: section (None = top level, server ~; "pid": server ~pid) -> dataclass
TUNABLE_SECTIONS = {None: BtParams, "pid": PidGains}


def retune(params, source, changes, section=None):
    """A live change of tunable keys (dynamic_reconfigure): ``params`` the current BtParams, ``source`` the
    parameter dict they came from, ``changes`` {key: value} of the top-level keys (``section`` None) or of
    the ``pid`` section. Returns (BtParams, the new source dict, {key: (old, new)} of the values that
    changed); raises ParamError, and nothing changes, on a key that is not tunable or a value or
    combination ``BtParams.from_dict`` refuses."""
    tunable = schema.tunables(TUNABLE_SECTIONS[section])
    where = "~" if section is None else "~%s." % section
    for key in changes:
        if key not in tunable:
            raise schema.ParamError("parameter '%s%s' is not live-tunable (%s are)" % (where, key, ", ".join(tunable)))
    new_source = dict(source)
    if section is None:
        new_source.update(changes)
    else:
        new_source[section] = dict(source.get(section) or {}, **changes)
    new = BtParams.from_dict(new_source)
    old_part, new_part = (params, new) if section is None else (getattr(params, section), getattr(new, section))
    changed = {key: (getattr(old_part, key), getattr(new_part, key)) for key in changes
               if getattr(old_part, key) != getattr(new_part, key)}
    return new, new_source, changed


def default_params_path():
    """``config/bt.yaml`` of this package: the source tree's, or the installed package's (install space)."""
    from agv_common.config import package_dir
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(package_dir("agv_bt", os.path.normpath(os.path.join(here, "..", ".."))), "config", "bt.yaml")


def load_params(path=None):
    return BtParams.from_dict(load_yaml(path or default_params_path()))
