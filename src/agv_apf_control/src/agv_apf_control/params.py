"""Parameters of the controller node (``config/control.yaml``), validated, no ROS.

``params_from_dict`` takes the node's private parameters (the YAML's top-level keys) and the
robot hardware (agv_common.config.RobotHardware) for the default velocity limits, and raises
``ParamError`` naming the key on any missing or invalid value.
"""
import math
from dataclasses import dataclass

from agv_common import schema

#: Where other robots' positions come from: paper = this robot's own camera (aruco/devices) only;
#: network = the other robots' own /robotM/ekf/odom; both = both fused (beyond the paper).
PERCEPTION_MODES = ("paper", "network", "both")


class ParamError(schema.ParamError):
    """A controller parameter is missing or invalid; the message names the key."""


@dataclass(frozen=True)
class ControlParams:
    k1: float                   # Eq. 60 gain on E_x, 1/s
    k2: float                   # Eq. 61 gain on v_d E_y, 1/m^2
    k3: float                   # Eq. 61 gain on E_theta, 1/s
    r_m: float                  # Eq. 50 r between two robot centres, m
    R_m: float                  # Eq. 50 R (activation radius) between two robot centres, m
    apf_gain: float             # scale of V (1 = Eq. 52 as written), dimensionless
    max_slope_per_m: float      # saturation of |gain dV/dl| near l = r, 1/m
    max_position_error_m: float  # limit of |p| (Eq. 54 position part) before the APF, m; < max_slope_per_m
    max_v_m_s: float            # |v| limit for the scaling, m/s
    max_omega_rad_s: float      # |omega| limit for the scaling, rad/s
    max_wheel_speed_m_s: float  # rim speed limit of each wheel for the scaling, m/s
    wheel_separation_m: float   # L of Eq. 42 (robot.yaml, not a tuning value), m
    rate_hz: float              # control loop and publishing rate, Hz
    odom_timeout_s: float       # ekf/odom older than this -> zero cmd_vel, s
    obstacle_memory_s: float    # how long a robot is remembered after its last sighting, s
    perception: str             # paper | network | both (PERCEPTION_MODES)
    log_throttle_s: float       # period of repeated warnings, s
    stale_growth_m_s: float     # r and R of a stale robot grow by this per s of age (>= 0; 0 = paper), m/s
    stale_grace_s: float        # ... beyond this age (about the report period; >= 0), s
    stale_growth_max_m: float   # ... up to this margin (>= 0), m
    tracker_accel_sigma_m_s2: float  # robot_tracker: white-noise acceleration std of a moving robot, m/s^2
    tracker_n_sigma: float      # robot_tracker: r and R grow by this x the position std, dimensionless
    tracker_min_sigma_m: float  # robot_tracker: floor of a measurement's position std, m


_REQUIRED_POSITIVE = ("k1", "k2", "k3", "r_m", "R_m", "apf_gain", "max_slope_per_m", "max_position_error_m",
                      "rate_hz", "odom_timeout_s", "obstacle_memory_s", "log_throttle_s",
                      "tracker_accel_sigma_m_s2", "tracker_n_sigma", "tracker_min_sigma_m")

_REQUIRED_NON_NEGATIVE = ("stale_growth_m_s", "stale_grace_s", "stale_growth_max_m")


def _number(d, key, minimum_ok=False):
    if key not in d:
        raise ParamError("missing parameter '~%s'" % key)
    try:
        value = float(d[key])
    except (TypeError, ValueError) as err:
        raise ParamError("parameter '~%s' must be a number, got %r" % (key, d[key])) from err
    if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not minimum_ok):
        raise ParamError("parameter '~%s' must be a finite number %s 0, got %r"
                         % (key, ">=" if minimum_ok else ">", d[key]))
    return value


def _limit(d, key, default):
    """An optional velocity limit: null/absent -> the robot's drive limit."""
    if d.get(key) is None:
        return float(default)
    return _number(d, key)


def params_from_dict(d, hardware):
    """Validate the private parameters ``d`` (dict) against ``hardware`` (RobotHardware)."""
    if not isinstance(d, dict):
        raise ParamError("the controller parameters must be a dict, got %r" % (d,))
    schema.reject_unknown(d, schema.key_tree(ControlParams), "~", ParamError)
    values = {key: _number(d, key) for key in _REQUIRED_POSITIVE}
    values.update({key: _number(d, key, minimum_ok=True) for key in _REQUIRED_NON_NEGATIVE})
    if values["R_m"] <= values["r_m"]:
        raise ParamError("parameter '~R_m' (%g) must exceed '~r_m' (%g)" % (values["R_m"], values["r_m"]))
    if values["max_position_error_m"] >= values["max_slope_per_m"]:
        raise ParamError("parameter '~max_position_error_m' (%g) must be below '~max_slope_per_m' (%g): else the "
                         "virtual robot could pull the robot into an obstacle"
                         % (values["max_position_error_m"], values["max_slope_per_m"]))
    perception = d.get("perception")
    if perception not in PERCEPTION_MODES:
        raise ParamError("parameter '~perception' must be one of %s, got %r"
                         % ("|".join(PERCEPTION_MODES), perception))
    return ControlParams(max_v_m_s=_limit(d, "max_v_m_s", hardware.drive.max_v_m_s),
                         max_omega_rad_s=_limit(d, "max_omega_rad_s", hardware.drive.max_omega_rad_s),
                         max_wheel_speed_m_s=_limit(d, "max_wheel_speed_m_s", hardware.drive.max_wheel_speed_m_s),
                         wheel_separation_m=float(hardware.drive.wheel_separation_m),
                         perception=perception, **values)
