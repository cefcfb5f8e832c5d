"""Parameters of the controller node (``config/control.yaml``) as their schema, no ROS.

Each key is declared with its unit, range and default in ``ControlParams`` (agv_common.schema);
``params_from_dict`` takes the node's private parameters (every key of the YAML) and the robot
hardware (agv_common.config.RobotHardware) for the default velocity limits, and raises ``ParamError``
(agv_common's) naming the key on an unknown (with the nearest declared name), missing or invalid value;
only the checks relating two keys are written here.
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
INF = math.inf


def _pos(unit, doc, default, **kw):
    return schema.ranged(unit, 0.0, INF, doc, min_open=True, default=default, **kw)


def _nonneg(unit, doc, default, **kw):
    return schema.ranged(unit, 0.0, INF, doc, default=default, **kw)


def _tunable(unit, maximum, doc, default):
    """Live-tunable (dynamic_reconfigure, cfg/Control.cfg): > 0 and at most ``maximum``."""
    return schema.ranged(unit, 0.0, maximum, doc, tunable=True, min_open=True, default=default)


@dataclass(frozen=True)
class ControlParams:
    """config/control.yaml as its schema (defaults = the YAML's values); the velocity limits default to the
    robot's drive (robot.yaml) and wheel_separation_m is always the robot's."""
    k1: float = _tunable("1/s", 5.0, "Eq. 60 gain on E_x", 0.25)
    k2: float = _tunable("1/m^2", 1000.0, "Eq. 61 gain on v_d E_y", 50.0)
    k3: float = _tunable("1/s", 10.0, "Eq. 61 gain on E_theta", 0.5)
    r_m: float = _tunable("m", 3.0, "Eq. 50 r between two robot centres (< R_m)", 0.45)
    R_m: float = _tunable("m", 5.0, "Eq. 50 R, activation radius between two robot centres", 1.0)
    apf_gain: float = _tunable("1", 10.0, "scale of V (1 = Eq. 52 as written)", 0.02)
    max_slope_per_m: float = _tunable("1/m", 100.0, "saturation of |gain dV/dl| near l = r", 1.0)
    max_position_error_m: float = _tunable("m", 5.0, "limit of |p| (Eq. 54) before the APF (< max_slope_per_m)", 0.5)
    max_v_m_s: float = _pos("m/s", "|v| limit for the scaling (null: robot.yaml drive.max_v_m_s)", None)
    max_omega_rad_s: float = _pos("rad/s", "|omega| limit for the scaling (null: robot.yaml's)", None)
    max_wheel_speed_m_s: float = _pos("m/s", "rim speed limit of each wheel for the scaling (null: robot.yaml's)",
                                      None)
    wheel_separation_m: float = _pos("m", "L of Eq. 42 (robot.yaml, not a tuning value)", None)
    rate_hz: float = _pos("Hz", "control loop and publishing rate", 20.0)
    odom_timeout_s: float = _pos("s", "ekf/odom older than this -> zero cmd_vel", 0.5)
    obstacle_memory_s: float = _pos("s", "how long a robot is remembered after its last sighting", 6.0)
    perception: str = schema.choice(PERCEPTION_MODES, "where other robots' positions come from", default="paper")
    log_throttle_s: float = _pos("s", "period of repeated warnings", 2.0)
    stale_growth_m_s: float = _nonneg("m/s", "r and R of a stale robot grow by this per s of age (0 = paper)", 0.25)
    stale_grace_s: float = _nonneg("s", "... beyond this age (about the report period)", 0.5)
    stale_growth_max_m: float = _nonneg("m", "... up to this margin", 1.0)
    tracker_accel_sigma_m_s2: float = _pos("m/s^2", "robot_tracker: white-noise acceleration std", 0.3)
    tracker_n_sigma: float = _pos("1", "robot_tracker: r and R grow by this x the position std", 2.0)
    tracker_min_sigma_m: float = _pos("m", "robot_tracker: floor of a measurement's position std", 0.01)
    avoidance: str = schema.choice(AVOIDANCE_MODES, "the way past the APF's local minima (controller.py)",
                                   default="vortex_yield")
    vortex_ratio: float = _pos("1", "rotational term / radial term of each obstacle", 1.0)
    vortex_fade_m: float = _pos("m", "rotational terms fade to 0 over this last distance before r", 0.1)
    prefer_right_deg: float = schema.ranged("deg", 0.0, 90.0, "pass on the left only if the obstacle is further "
                                            "right than this", max_open=True, default=20.0)
    approach_rate_per_s: float = _nonneg("1/s", "approach speed <= this x clearance l - r (0 = off, the paper)", 1.0)
    yield_start_m: float = _pos("m", "yield: the leader slows once its robot is this far from it", 0.1)
    yield_full_m: float = _pos("m", "... down to yield_min_rate at this distance (> yield_start_m)", 0.4)
    yield_min_rate: float = schema.ranged("1", 0.0, 1.0, "... slowest clock rate of the leader", min_open=True,
                                          default=0.2)
    yield_max_rate: float = schema.ranged("1", 1.0, INF, "... catch-up: fastest clock rate behind the common clock",
                                          default=2.0)
    goal_release_m: float = _pos("m", "ended leader: the APF fades to 0 within this of the goal", 0.3)
    posture_gamma: float = _pos("1/s", "ended leader: posture_law's gain on the distance", 0.5)
    posture_k_alpha: float = _pos("1/s", "ended leader: posture_law's gain on alpha", 0.5)
    posture_h: float = _pos("1", "ended leader: posture_law's weight of theta", 1.0)
    posture_hold_m: float = _pos("m", "ended leader: Eqs. 60-61 hold the pose within this of the goal", 0.02)
    roundabout_bias_m: float = _pos("m", "vortex: a pair turns clockwise only if its relative motion misses by more",
                                    0.1)
    lateral_speed_floor_m_s: float = _pos("m/s", "Eq. 61's lateral term uses at least this speed (not paper)", 0.03)
    wall_clearance_m: float = _pos("m", "approach limit: r of an arena wall (robot centre to wall)", 0.25)
    wall_range_m: float = _pos("m", "... its R; the APF push into a closer wall is removed", 0.5)
    stall_speed_m_s: float = _pos("m/s", "stall: |v| below this counts as held back", 0.02)
    stall_time_s: float = _pos("s", "stall: held back this long -> rotational terms on", 3.0)


def params_from_dict(d, hardware):
    """Validate the private parameters ``d`` (dict; every key of control.yaml) against ``hardware``
    (RobotHardware): a velocity limit null or absent is the drive's, wheel_separation_m is the robot's."""
    if not isinstance(d, dict):
        raise ParamError("the controller parameters must be a dict, got %r" % (d,))
    drive = hardware.drive
    given = dict(d, wheel_separation_m=float(drive.wheel_separation_m))
    for key in ("max_v_m_s", "max_omega_rad_s", "max_wheel_speed_m_s"):
        if given.get(key) is None:
            given[key] = float(getattr(drive, key))
    p = schema.read(ControlParams, given, require_all=True)
    if p.R_m <= p.r_m:
        raise ParamError("parameter '~R_m' (%g) must exceed '~r_m' (%g)" % (p.R_m, p.r_m))
    if p.max_position_error_m >= p.max_slope_per_m:
        raise ParamError("parameter '~max_position_error_m' (%g) must be below '~max_slope_per_m' (%g): else the "
                         "virtual robot could pull the robot into an obstacle" % (p.max_position_error_m,
                                                                                  p.max_slope_per_m))
    if p.yield_full_m <= p.yield_start_m:
        raise ParamError("parameter '~yield_full_m' (%g) must exceed '~yield_start_m' (%g)"
                         % (p.yield_full_m, p.yield_start_m))
    if p.wall_range_m <= p.wall_clearance_m:
        raise ParamError("parameter '~wall_range_m' (%g) must exceed '~wall_clearance_m' (%g)"
                         % (p.wall_range_m, p.wall_clearance_m))
    return p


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
