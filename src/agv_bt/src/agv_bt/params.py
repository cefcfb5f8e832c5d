"""The behaviour tree's parameters (``config/bt.yaml``) as a validated dataclass (no ROS).

``BtParams.from_dict`` takes the node's private parameters (``rospy.get_param("~")``) or the
parsed YAML file, keeps the defaults of ``bt.yaml`` for missing keys and raises
``agv_common.config.ConfigError`` naming the key for a value that is not a number or out of range.
"""
import math
import os
from dataclasses import dataclass, field, fields

from agv_common.config import ConfigError, load_yaml
from agv_common.schema import key_tree, reject_unknown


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
    kp: float = 0.8
    ki: float = 1.0
    kd: float = 0.0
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
        return cls(**values)


@dataclass(frozen=True)
class BtParams:
    """Durations (s), rates (Hz) and landmark-choice limits of the perception tree (SPEC Sec. 11)."""
    tick_rate_hz: float = 10.0
    landmarks_duration_s: float = 5.0
    straight_duration_s: float = 5.0
    track_duration_s: float = 5.0
    robot_lost_timeout_s: float = 1.0
    detection_memory_s: float = 10.0
    reacquire_timeout_s: float = 2.0
    landmark_max_distance_m: float = 5.0
    landmark_max_view_angle_rad: float = 1.05
    servo_margin_rad: float = 0.05
    platform_history_s: float = 2.0
    pid: PidGains = field(default_factory=PidGains)

    @classmethod
    def from_dict(cls, d):
        """Validate a dict of the keys of ``bt.yaml``; missing keys keep their defaults."""
        d = d if isinstance(d, dict) else {}
        reject_unknown(d, key_tree(BtParams), "~")
        values = {f.name: _number(d, f.name, f.default, "~") for f in fields(cls) if f.name != "pid"}
        for key, value in values.items():
            if key == "servo_margin_rad":
                _check(value >= 0.0, "~", key, value, ">= 0")
            else:
                _check(value > 0.0, "~", key, value, "> 0")
        _check(values["detection_memory_s"] >= values["robot_lost_timeout_s"], "~", "detection_memory_s",
               values["detection_memory_s"], ">= ~robot_lost_timeout_s")
        angle = values["landmark_max_view_angle_rad"]
        _check(angle < math.pi / 2.0, "~", "landmark_max_view_angle_rad", angle, "in (0, pi/2)")
        return cls(pid=PidGains.from_dict(d.get("pid", {}) or {}, "~pid."), **values)

    @property
    def tick_period_s(self):
        return 1.0 / self.tick_rate_hz


def default_params_path():
    """``config/bt.yaml`` of this package in the source tree (tests and tools outside ROS)."""
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "..", "config", "bt.yaml"))


def load_params(path=None):
    return BtParams.from_dict(load_yaml(path or default_params_path()))
