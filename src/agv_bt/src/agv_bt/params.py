"""The behaviour tree's parameters (``config/bt.yaml``) as a validated dataclass (no ROS).

``BtParams.from_dict`` takes the node's private parameters (``rospy.get_param("~")``) or the
parsed YAML file, keeps the defaults of ``bt.yaml`` for missing keys and raises
``agv_common.config.ConfigError`` naming the key for a value that is not a number or out of range.
"""
import math
import os
from dataclasses import dataclass, field, fields

from agv_apf_control.robot_tracker import TrackerParams
from agv_bt.risk import RiskParams
from agv_common.config import ConfigError, load_yaml
from agv_common import schema
from agv_common.schema import key_tree, reject_unknown

TRACKER_MIN_SIGMA_M = 0.01   # floor of a sighting's position std in the tree's tracker, m (as the control's)


def _number(d, key, default, where):
    value = d.get(key, default) if isinstance(d, dict) else default
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise ConfigError("parameter '%s%s' must be a number, got %r" % (where, key, value)) from err
    if not math.isfinite(value):
        raise ConfigError("parameter '%s%s' must be finite, got %r" % (where, key, value))
    return value


def _check(ok, where, key, value, rule):
    if not ok:
        raise ConfigError("parameter '%s%s' must be %s, got %r" % (where, key, rule, value))


@dataclass(frozen=True)
class PidGains:
    """Gains of the platform PID (SPEC Sec. 8): u = kp e + ki int(e dt) + kd de/dt, e in rad."""
    # live-tunable (dynamic_reconfigure server ~pid, cfg/BtPid.cfg)
    kp: float = schema.ranged("rad/rad", 0.0, 1.0, "PID proportional gain (> 0)", tunable=True, default=0.8)
    ki: float = schema.ranged("1/s", 0.0, 10.0, "PID integral gain", tunable=True, default=1.0)
    kd: float = schema.ranged("s", 0.0, 10.0, "PID derivative gain", tunable=True, default=0.0)
    integral_limit_rad_s: float = 0.25
    integral_band_rad: float = 0.1
    max_dt_s: float = 0.5

    @classmethod
    def from_dict(cls, d, where="pid."):
        values = {f.name: _number(d, f.name, f.default, where) for f in fields(cls)}
        _check(0.0 < values["kp"] <= 1.0, where, "kp", values["kp"], "in (0, 1]")
        for key in ("ki", "kd"):
            _check(values[key] >= 0.0, where, key, values[key], ">= 0")
        for key in ("integral_limit_rad_s", "integral_band_rad", "max_dt_s"):
            _check(values[key] > 0.0, where, key, values[key], "> 0")
        schema.check_ranges(values, cls, where, ConfigError)
        return cls(**values)


@dataclass(frozen=True)
class SearchParams:
    """The search for robots not seen yet (agv_bt.search, risk policy only; beyond the paper, issue 22)."""
    enabled: bool = True
    sectors: int = 12
    detection_range_m: float = 2.5
    unknown_speed_m_s: float = 0.1
    dwell_s: float = 0.2
    fov_margin_rad: float = 0.05
    max_duration_s: float = 3.0

    @classmethod
    def from_dict(cls, d, where="search."):
        d = d if isinstance(d, dict) else {}
        enabled = d.get("enabled", cls.enabled)
        _check(isinstance(enabled, bool), where, "enabled", enabled, "true or false")
        values = {f.name: _number(d, f.name, f.default, where) for f in fields(cls) if f.name != "enabled"}
        _check(values["sectors"] == int(values["sectors"]) and values["sectors"] >= 4, where, "sectors",
               values["sectors"], "an integer >= 4")
        for key in ("detection_range_m", "unknown_speed_m_s", "dwell_s", "max_duration_s"):
            _check(values[key] > 0.0, where, key, values[key], "> 0")
        _check(values["fov_margin_rad"] >= 0.0, where, "fov_margin_rad", values["fov_margin_rad"], ">= 0")
        values["sectors"] = int(values["sectors"])
        return cls(enabled=enabled, **values)

    def coverage(self, hardware):
        """agv_bt.search.CoverageParams for ``RobotHardware`` (camera view, body radius)."""
        from agv_bt.search import CoverageParams, half_fov_rad
        return CoverageParams(self.sectors, self.detection_range_m, self.unknown_speed_m_s, self.dwell_s,
                              self.fov_margin_rad, half_fov_rad(hardware.camera), 2.0 * hardware.body_radius_m)


#: Which remembered robot "Look towards Closest Robot" tracks: risk = the highest risk score
#: (agv_bt.risk, issue 22); closest = the paper's rule (the nearest one).
TARGET_POLICIES = ("risk", "closest")


@dataclass(frozen=True)
class BtParams:
    """Durations (s), rates (Hz) and landmark-choice limits of the perception tree (SPEC Sec. 11)."""
    tick_rate_hz: float = 10.0
    # live-tunable (dynamic_reconfigure server ~, cfg/Bt.cfg): the phase lengths
    landmarks_duration_s: float = schema.ranged("s", 0.0, 120.0, "Look towards Landmarks phase (risk: longest)",
                                                tunable=True, default=5.0)
    straight_duration_s: float = schema.ranged("s", 0.0, 120.0, "Look straight phase", tunable=True, default=5.0)
    track_duration_s: float = schema.ranged("s", 0.0, 120.0, "Look towards Closest Robot phase", tunable=True,
                                            default=5.0)
    robot_lost_timeout_s: float = 1.0
    detection_memory_s: float = 10.0
    reacquire_timeout_s: float = 2.0
    landmark_max_distance_m: float = 5.0
    landmark_max_view_angle_rad: float = 1.05
    servo_margin_rad: float = 0.05
    platform_history_s: float = 2.0
    landmarks_min_duration_s: float = 2.0
    landmark_sigma_m: float = 0.01
    landmark_on_target_rad: float = 0.05
    risk_horizon_s: float = 8.0
    risk_step_s: float = 0.5
    risk_n_sigma: float = 2.0
    risk_reach_m: float = 1.0
    risk_staleness_m_per_s: float = 0.1
    risk_yield_m: float = 0.5
    tracker_accel_sigma_m_s2: float = 0.3
    target_policy: str = "risk"
    pid: PidGains = field(default_factory=PidGains)
    search: SearchParams = field(default_factory=SearchParams)

    @classmethod
    def from_dict(cls, d):
        """Validate a dict of the keys of ``bt.yaml``; missing keys keep their defaults."""
        d = d if isinstance(d, dict) else {}
        reject_unknown(d, key_tree(BtParams), "~")
        values = {f.name: _number(d, f.name, f.default, "~") for f in fields(cls)
                  if f.name not in ("pid", "target_policy", "search")}
        for key, value in values.items():
            if key in ("servo_margin_rad", "risk_staleness_m_per_s"):
                _check(value >= 0.0, "~", key, value, ">= 0")
            else:
                _check(value > 0.0, "~", key, value, "> 0")
        schema.check_ranges(values, cls, "~", ConfigError)
        _check(values["detection_memory_s"] >= values["robot_lost_timeout_s"], "~", "detection_memory_s",
               values["detection_memory_s"], ">= ~robot_lost_timeout_s")
        angle = values["landmark_max_view_angle_rad"]
        _check(angle < math.pi / 2.0, "~", "landmark_max_view_angle_rad", angle, "in (0, pi/2)")
        policy = d.get("target_policy", cls.target_policy)
        _check(policy in TARGET_POLICIES, "~", "target_policy", policy, " | ".join(TARGET_POLICIES))
        _check(policy != "risk" or values["landmarks_min_duration_s"] <= values["landmarks_duration_s"], "~",
               "landmarks_min_duration_s", values["landmarks_min_duration_s"], "<= ~landmarks_duration_s (risk)")
        return cls(pid=PidGains.from_dict(d.get("pid", {}) or {}, "~pid."), target_policy=policy,
                   search=SearchParams.from_dict(d.get("search", {}) or {}, "~search."), **values)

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
    changed); raises ConfigError, and nothing changes, on a key that is not tunable or a value or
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
