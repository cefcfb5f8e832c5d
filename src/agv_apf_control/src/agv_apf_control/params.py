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
# ways out of the APF's local minima (controller.py): rotational terms always / after a stall, and
# leader-aware yielding (the virtual robot slows while its robot is held back)
AVOIDANCE_MODES = ("paper", "vortex", "stall", "yield", "vortex_yield", "stall_yield")


ParamError = schema.ParamError     # agv_common's one error class (a bad parameter; the message names the key)


@dataclass(frozen=True)
class ControlParams:
    # live-tunable (dynamic_reconfigure, cfg/Control.cfg): range checked at start and on every change
    k1: float = schema.ranged("1/s", 0.0, 5.0, "Eq. 60 gain on E_x", tunable=True)
    k2: float = schema.ranged("1/m^2", 0.0, 1000.0, "Eq. 61 gain on v_d E_y", tunable=True)
    k3: float = schema.ranged("1/s", 0.0, 10.0, "Eq. 61 gain on E_theta", tunable=True)
    r_m: float = schema.ranged("m", 0.0, 3.0, "Eq. 50 r between two robot centres (< R_m)", tunable=True)
    R_m: float = schema.ranged("m", 0.0, 5.0, "Eq. 50 R, activation radius between two robot centres",
                               tunable=True)
    apf_gain: float = schema.ranged("1", 0.0, 10.0, "scale of V (1 = Eq. 52 as written)", tunable=True)
    max_slope_per_m: float = schema.ranged("1/m", 0.0, 100.0, "saturation of |gain dV/dl| near l = r",
                                           tunable=True)
    max_position_error_m: float = schema.ranged("m", 0.0, 5.0, "limit of |p| (Eq. 54) before the APF "
                                                "(< max_slope_per_m)", tunable=True)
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
    avoidance: str = "vortex_yield"  # AVOIDANCE_MODES (controller.py)
    vortex_ratio: float = 1.0   # rotational term / radial term of each obstacle, dimensionless (> 0)
    vortex_fade_m: float = 0.1  # rotational terms fade to 0 over this last distance before r of any obstacle, m
    prefer_right_deg: float = 20.0  # pass on the left only if the obstacle is further right than this, deg
    approach_rate_per_s: float = 0.0  # approach speed <= this x clearance l - r (0 = off, the paper), 1/s
    yield_start_m: float = 0.1      # yield: the leader slows once its robot is this far from it, m
    yield_full_m: float = 0.4       # ... down to yield_min_rate at this distance and beyond (> yield_start_m), m
    yield_min_rate: float = 0.2     # ... slowest clock rate of the leader, (0, 1]
    yield_max_rate: float = 1.0     # ... catch-up: fastest clock rate while behind the common clock, >= 1
    goal_release_m: float = 0.3     # ended leader: the APF fades to 0 within this of the goal (Ge & Cui), m
    posture_gamma: float = 0.5      # ended leader: posture_law's gain on the distance e (v = gamma e cos(alpha)), 1/s
    posture_k_alpha: float = 0.5    # ended leader: posture_law's gain on alpha, 1/s
    posture_h: float = 1.0          # ended leader: posture_law's weight of theta, dimensionless
    posture_hold_m: float = 0.02    # ended leader: Eqs. 60-61 hold the pose within this of the goal, m
    roundabout_bias_m: float = 0.1  # vortex: a pair turns clockwise only if its relative motion misses by more, m
    lateral_speed_floor_m_s: float = 0.03  # Eq. 61's lateral term uses at least this speed (not paper), m/s
    wall_clearance_m: float = 0.25  # approach limit: r of an arena wall (robot centre to wall), m
    wall_range_m: float = 0.5       # ... its R; the APF push into a wall closer than this is removed, m
    stall_speed_m_s: float = 0.01  # stall: |v| below this counts as held back, m/s
    stall_time_s: float = 2.0      # stall: held back this long -> rotational terms on, s


_REQUIRED_POSITIVE = ("k1", "k2", "k3", "r_m", "R_m", "apf_gain", "max_slope_per_m", "max_position_error_m",
                      "rate_hz", "odom_timeout_s", "obstacle_memory_s", "log_throttle_s",
                      "tracker_accel_sigma_m_s2", "tracker_n_sigma", "tracker_min_sigma_m")

_REQUIRED_NON_NEGATIVE = ("stale_growth_m_s", "stale_grace_s", "stale_growth_max_m")

_AVOIDANCE_POSITIVE = ("vortex_ratio", "vortex_fade_m", "yield_start_m", "yield_full_m", "yield_min_rate",
                       "stall_speed_m_s", "stall_time_s", "goal_release_m", "posture_gamma", "posture_k_alpha",
                       "posture_h", "posture_hold_m", "wall_clearance_m", "wall_range_m", "roundabout_bias_m",
                       "lateral_speed_floor_m_s")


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
    schema.check_ranges(values, ControlParams, "~", ParamError)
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
    avoidance = d.get("avoidance")
    if avoidance not in AVOIDANCE_MODES:
        raise ParamError("parameter '~avoidance' must be one of %s, got %r" % ("|".join(AVOIDANCE_MODES), avoidance))
    values.update({key: _number(d, key) for key in _AVOIDANCE_POSITIVE})
    values["yield_max_rate"] = _number(d, "yield_max_rate")
    if values["yield_max_rate"] < 1.0:
        raise ParamError("parameter '~yield_max_rate' must be at least 1, got %r" % (d["yield_max_rate"],))
    if values["yield_full_m"] <= values["yield_start_m"] or values["yield_min_rate"] > 1.0:
        raise ParamError("parameters '~yield_full_m' (%g) must exceed '~yield_start_m' (%g) and '~yield_min_rate' "
                         "(%g) be at most 1"
                         % (values["yield_full_m"], values["yield_start_m"], values["yield_min_rate"]))
    if values["wall_range_m"] <= values["wall_clearance_m"]:
        raise ParamError("parameter '~wall_range_m' (%g) must exceed '~wall_clearance_m' (%g)"
                         % (values["wall_range_m"], values["wall_clearance_m"]))
    values["approach_rate_per_s"] = _number(d, "approach_rate_per_s", minimum_ok=True)
    values["prefer_right_deg"] = _number(d, "prefer_right_deg", minimum_ok=True)
    if values["prefer_right_deg"] >= 90.0:
        raise ParamError("parameter '~prefer_right_deg' must be below 90, got %r" % (d["prefer_right_deg"],))
    return ControlParams(avoidance=avoidance,
                         max_v_m_s=_limit(d, "max_v_m_s", hardware.drive.max_v_m_s),
                         max_omega_rad_s=_limit(d, "max_omega_rad_s", hardware.drive.max_omega_rad_s),
                         max_wheel_speed_m_s=_limit(d, "max_wheel_speed_m_s", hardware.drive.max_wheel_speed_m_s),
                         wheel_separation_m=float(hardware.drive.wheel_separation_m),
                         perception=perception, **values)


def retune(source, changes, hardware):
    """A live change of tunable keys (dynamic_reconfigure): ``source`` is the parameter dict the
    current ControlParams came from, ``changes`` {key: value}. Returns (ControlParams, the new source
    dict, {key: (old, new)} of the values that changed). Raises ParamError, and nothing changes, on a
    key that is not tunable or any value or combination ``params_from_dict`` refuses (R_m <= r_m...)."""
    tunable = schema.tunables(ControlParams)
    for key in changes:
        if key not in tunable:
            raise ParamError("parameter '~%s' is not live-tunable (%s are)" % (key, ", ".join(tunable)))
    new_source = dict(source, **changes)
    params = params_from_dict(new_source, hardware)
    changed = {key: (source[key], value) for key, value in changes.items() if float(value) != float(source[key])}
    return params, new_source, changed
