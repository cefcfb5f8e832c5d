"""Parameters of the EKF (config/ekf.yaml) as their schema, and the drive geometry it needs (no ROS).

``ekf_params_from_dict`` takes the node's private parameters (the YAML's top-level keys, every one
required) and fails with ``agv_common.schema.ParamError`` (``ParamsError`` here) naming the key; each
key is declared with its unit, range and default (the YAML's value) in ``EkfParams``. ``drive_from_robot``
extracts the wheel geometry from the robot hardware (``agv_common.config.RobotHardware``).
"""
import math
from dataclasses import dataclass
from typing import Tuple

from agv_common import schema
from agv_common.schema import ParamError, choice, flag, integer, names, ranged

INIT_SOURCES = ("scenario", "landmark")
LANDMARK_COVARIANCE_SOURCES = ("message", "param")
INF = math.inf
STATE = ("x", "y", "theta", "v", "omega")

ParamsError = ParamError     # agv_common's one error class, under this module's historical name


def _positive(unit, doc, default, **kwargs):
    return ranged(unit, 0.0, INF, doc, min_open=True, default=default, **kwargs)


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
    """Validated contents of config/ekf.yaml (meanings in its comments); defaults = the YAML's values."""
    init_from: str = choice(INIT_SOURCES, "where the filter starts", default="scenario")
    initial_std: Tuple[float, float, float, float, float] = _positive(
        "m, m, rad, m/s, rad/s", "initial state std", (0.1, 0.1, 0.1, 0.1, 0.1), components=STATE)
    # live-tunable (dynamic_reconfigure, cfg/Ekf.cfg), one entry per element
    process_noise_density: Tuple[float, float, float, float, float] = ranged(
        "m^2/s, m^2/s, rad^2/s, (m/s)^2/s, (rad/s)^2/s", 0.0, 10.0, "process noise density (Q = diag * dt)",
        tunable=True, components=STATE, min_open=True, default=(1.0e-5, 1.0e-5, 4.0e-5, 0.05, 0.5))
    encoder_std: Tuple[float, float] = _positive("m/s, rad/s", "std of the encoder speeds", (0.001, 0.005),
                                                 components=("v", "omega"))
    landmark_covariance: str = choice(LANDMARK_COVARIANCE_SOURCES, "R of a fix: the message's or landmark_std",
                                      default="message")
    landmark_std: Tuple[float, float, float] = _positive("m, m, rad", "R of a fix with landmark_covariance param",
                                                         (0.02, 0.02, 0.02), components=("x", "y", "theta"))
    # live-tunable (dynamic_reconfigure, cfg/Ekf.cfg)
    landmark_covariance_scale: float = ranged("1", 0.0, 100.0, "scale of each fix's covariance", tunable=True,
                                              min_open=True, default=1.0)
    gate_chi2: float = ranged("1", 0.0, 1000.0, "Mahalanobis gate of a landmark update (chi-square, 3 DOF)",
                              tunable=True, min_open=True, default=16.266)
    recovery_min_fixes: int = integer("1", 2, INF, "lock-out recovery: agreeing gated-out fixes needed", default=8)
    recovery_min_landmarks: int = integer("1", 1, INF, "lock-out recovery: from this many landmarks", default=2)
    recovery_window_s: float = _positive("s", "lock-out recovery: gated-out fixes kept this long", 3.0)
    recovery_min_span_s: float = ranged("s", 0.0, INF, "lock-out recovery: agreeing fixes spread over this",
                                        default=0.5)
    recovery_consensus_chi2: float = _positive("1", "lock-out recovery: agreement gate", 48.8)
    recovery_servo_confirmed: bool = flag("lock-out recovery: one landmark suffices when servo-confirmed",
                                          default=True)
    recovery_max_heading_spread_rad: float = _positive("rad", "lock-out recovery: agreeing headings within", 0.1)
    servo_confirm_window_s: float = _positive("s", "servo readings on both sides of the image stamp within", 0.1)
    servo_confirm_tolerance_rad: float = _positive("rad", "servo readings agree within", 0.006)
    wheel_ticks_publishers: Tuple[str, ...] = names("nodes trusted on wheel_ticks", default=())
    joint_states_publishers: Tuple[str, ...] = names("nodes trusted on platform/joint_states", default=())
    landmarks_publishers: Tuple[str, ...] = names("nodes trusted on aruco/landmarks", default=())
    history_s: float = _positive("s", "measurement history kept for late measurements", 1.0)
    tick_jump_margin: float = _positive("1", "a tick step beyond this times the wheel's reach is a jump", 1.5)
    tick_jump_slack_ticks: int = integer("ticks", 0, INF, "ticks always allowed beyond the reach", default=4)
    tick_stamp_jitter_s: float = ranged("s", 0.0, INF, "stamp jitter allowed on wheel_ticks", default=0.01)
    min_variance: float = _positive("1", "eigenvalue floor of P", 1.0e-12)
    unobserved_variance: float = _positive("1", "variance of a state the fixes do not observe", 1.0e6)
    diagnostics_period_s: float = _positive("s", "/diagnostics period", 1.0)
    log_throttle_s: float = _positive("s", "period of repeated warnings", 5.0)


def ekf_params_from_dict(d):
    """Validate the private parameter dict of ekf_node (every key of config/ekf.yaml); raises ParamError
    naming a bad key."""
    params = schema.read(EkfParams, d, require_all=True)
    if not params.recovery_min_span_s < params.recovery_window_s:
        raise ParamError("parameter '~recovery_min_span_s' must be >= 0 and < recovery_window_s (%g), got %r"
                         % (params.recovery_window_s, params.recovery_min_span_s))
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
