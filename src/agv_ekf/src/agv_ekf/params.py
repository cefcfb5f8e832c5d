"""Parameters of the EKF (config/ekf.yaml) and of the drive it needs, validated (no ROS).

``ekf_params_from_dict`` takes the node's private parameters (the YAML's top-level keys) and
fails with ``ParamsError`` naming the key; ``drive_from_robot`` extracts the wheel geometry from
the robot hardware (``agv_common.config.RobotHardware``).
"""
import math
from dataclasses import dataclass
from typing import Tuple

from agv_common import schema
from agv_common.schema import ParamError, key_tree, reject_unknown

INIT_SOURCES = ("scenario", "landmark")
LANDMARK_COVARIANCE_SOURCES = ("message", "param")


class ParamsError(ParamError):
    """An EKF parameter is unknown, missing or invalid; the message names the key."""


@dataclass(frozen=True)
class DriveGeometry:
    """Wheel geometry of Eqs. 37-42: r_w (m), L (m), N_ticks, and the wheel speed limit (m/s)."""
    wheel_radius_m: float
    wheel_separation_m: float
    ticks_per_revolution: int
    max_wheel_speed_m_s: float
    max_wheel_accel_m_s2: float = math.inf   # inf: no acceleration check


@dataclass(frozen=True)
class EkfParams:
    """Validated contents of config/ekf.yaml (meanings and units are documented there)."""
    init_from: str
    initial_std: Tuple[float, float, float, float, float]
    process_noise_density: Tuple[float, float, float, float, float] = schema.ranged(
        "m^2/s, m^2/s, rad^2/s, (m/s)^2/s, (rad/s)^2/s", 0.0, 10.0, "process noise density (Q = diag * dt)",
        tunable=True, components=("x", "y", "theta", "v", "omega"))     # live-tunable, one entry per element
    encoder_std: Tuple[float, float]
    landmark_covariance: str
    landmark_std: Tuple[float, float, float]
    # live-tunable (dynamic_reconfigure, cfg/Ekf.cfg): range checked at start and on every change
    landmark_covariance_scale: float = schema.ranged("1", 0.0, 100.0, "scale of each fix's covariance", tunable=True)
    gate_chi2: float = schema.ranged("1", 0.0, 1000.0, "Mahalanobis gate of a landmark update (chi-square, 3 DOF)",
                                     tunable=True)
    recovery_min_fixes: int
    recovery_min_landmarks: int
    recovery_window_s: float
    recovery_min_span_s: float
    recovery_consensus_chi2: float
    recovery_servo_confirmed: bool
    recovery_max_heading_spread_rad: float
    servo_confirm_window_s: float
    servo_confirm_tolerance_rad: float
    wheel_ticks_publishers: Tuple[str, ...]
    joint_states_publishers: Tuple[str, ...]
    landmarks_publishers: Tuple[str, ...]
    history_s: float
    tick_jump_margin: float
    tick_jump_slack_ticks: int
    tick_stamp_jitter_s: float
    min_variance: float
    unobserved_variance: float
    diagnostics_period_s: float
    log_throttle_s: float


def _require(d, key):
    if not isinstance(d, dict) or key not in d:
        raise ParamsError("missing EKF parameter '~%s' (config/ekf.yaml)" % key)
    return d[key]


def _number(d, key, positive=True):
    value = _require(d, key)
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise ParamsError("EKF parameter '~%s' must be a number, got %r" % (key, value)) from err
    if not math.isfinite(value) or (positive and value <= 0.0):
        raise ParamsError("EKF parameter '~%s' must be a finite number > 0, got %r" % (key, value))
    return value


def _vector(d, key, length):
    value = _require(d, key)
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise ParamsError("EKF parameter '~%s' must be a list of %d numbers, got %r" % (key, length, value))
    return tuple(_number({key: v}, key) for v in value)


def _choice(d, key, choices):
    value = _require(d, key)
    if value not in choices:
        raise ParamsError("EKF parameter '~%s' must be one of %s, got %r" % (key, ", ".join(choices), value))
    return value


def _bool(d, key):
    value = _require(d, key)
    if not isinstance(value, bool):
        raise ParamsError("EKF parameter '~%s' must be true or false, got %r" % (key, value))
    return value


def _names(d, key):
    value = _require(d, key)
    if not isinstance(value, (list, tuple)) or not all(isinstance(n, str) and n for n in value):
        raise ParamsError("EKF parameter '~%s' must be a list of node names ([] = any), got %r" % (key, value))
    return tuple(value)


def ekf_params_from_dict(d):
    """Validate the private parameter dict of ekf_node; raises ParamsError naming a bad key."""
    reject_unknown(d, key_tree(EkfParams), "~", ParamsError)
    slack = _number(d, "tick_jump_slack_ticks", positive=False)
    if slack < 0 or slack != int(slack):
        raise ParamsError("EKF parameter '~tick_jump_slack_ticks' must be an integer >= 0, got %r" % slack)
    min_fixes = _number(d, "recovery_min_fixes")
    if min_fixes < 2 or min_fixes != int(min_fixes):
        raise ParamsError("EKF parameter '~recovery_min_fixes' must be an integer >= 2, got %r" % min_fixes)
    min_landmarks = _number(d, "recovery_min_landmarks")
    if min_landmarks != int(min_landmarks):
        raise ParamsError("EKF parameter '~recovery_min_landmarks' must be an integer >= 1, got %r" % min_landmarks)
    window_s = _number(d, "recovery_window_s")
    min_span_s = _number(d, "recovery_min_span_s", positive=False)
    if not 0.0 <= min_span_s < window_s:
        raise ParamsError("EKF parameter '~recovery_min_span_s' must be >= 0 and < recovery_window_s (%g), got %r"
                          % (window_s, min_span_s))
    params = EkfParams(
        init_from=_choice(d, "init_from", INIT_SOURCES),
        initial_std=_vector(d, "initial_std", 5),
        process_noise_density=_vector(d, "process_noise_density", 5),
        encoder_std=_vector(d, "encoder_std", 2),
        landmark_covariance=_choice(d, "landmark_covariance", LANDMARK_COVARIANCE_SOURCES),
        landmark_std=_vector(d, "landmark_std", 3),
        landmark_covariance_scale=_number(d, "landmark_covariance_scale"),
        gate_chi2=_number(d, "gate_chi2"),
        recovery_min_fixes=int(min_fixes),
        recovery_min_landmarks=int(min_landmarks),
        recovery_window_s=window_s,
        recovery_min_span_s=min_span_s,
        recovery_consensus_chi2=_number(d, "recovery_consensus_chi2"),
        recovery_servo_confirmed=_bool(d, "recovery_servo_confirmed"),
        recovery_max_heading_spread_rad=_number(d, "recovery_max_heading_spread_rad"),
        servo_confirm_window_s=_number(d, "servo_confirm_window_s"),
        servo_confirm_tolerance_rad=_number(d, "servo_confirm_tolerance_rad"),
        wheel_ticks_publishers=_names(d, "wheel_ticks_publishers"),
        joint_states_publishers=_names(d, "joint_states_publishers"),
        landmarks_publishers=_names(d, "landmarks_publishers"),
        history_s=_number(d, "history_s"),
        tick_jump_margin=_number(d, "tick_jump_margin"),
        tick_jump_slack_ticks=int(slack),
        tick_stamp_jitter_s=_number(d, "tick_stamp_jitter_s", positive=False),
        min_variance=_number(d, "min_variance"),
        unobserved_variance=_number(d, "unobserved_variance"),
        diagnostics_period_s=_number(d, "diagnostics_period_s"),
        log_throttle_s=_number(d, "log_throttle_s"),
    )
    schema.check_ranges({key: getattr(params, key) for key in schema.ranges(EkfParams)}, EkfParams, "~", ParamsError)
    return params


def retune(source, changes):
    """A live change of tunable keys (dynamic_reconfigure): ``source`` is the parameter dict the current
    EkfParams came from, ``changes`` {key: value}. Returns (EkfParams, the new source dict, {key: (old,
    new)} of the values that changed); raises ParamsError, and nothing changes, on a key that is not
    tunable or a value ``ekf_params_from_dict`` refuses."""
    tunable = schema.tunables(EkfParams)
    for key in changes:
        if key not in tunable:
            raise ParamsError("EKF parameter '~%s' is not live-tunable (%s are)" % (key, ", ".join(tunable)))
    new_source = dict(source, **changes)
    params = ekf_params_from_dict(new_source)
    changed = {key: (source[key], value) for key, value in changes.items() if _floats(value) != _floats(source[key])}
    return params, new_source, changed


def _floats(value):
    return [float(v) for v in value] if isinstance(value, (list, tuple)) else [float(value)]


def drive_from_robot(robot):
    """DriveGeometry from an ``agv_common.config.RobotHardware`` (already validated there)."""
    drive = robot.drive
    return DriveGeometry(drive.wheel_radius_m, drive.wheel_separation_m, int(drive.ticks_per_revolution),
                         drive.max_wheel_speed_m_s, drive.max_wheel_accel_m_s2)


def default_params_path():
    """config/ekf.yaml of this package: the source tree's, or the installed package's (tests, bench)."""
    import os
    from agv_common.config import package_dir
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(package_dir("agv_ekf", os.path.normpath(os.path.join(here, "..", ".."))), "config", "ekf.yaml")


def load_default_params():
    """EkfParams from config/ekf.yaml (tests, bench)."""
    from agv_common.config import load_yaml
    return ekf_params_from_dict(load_yaml(default_params_path()))
