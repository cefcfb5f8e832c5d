"""The simulator's parameters (``config/sim.yaml``) as their schema (no ROS).

Every number of the simulator lives in ``config/sim.yaml``; each key is declared here with its unit,
range and default (the same values, so that tools and tests can build the models without a file).
An unknown key is refused with the nearest declared name, a wrong value with
``agv_common.schema.ParamError`` (``SimParamError`` here) naming the key; ``validate`` keeps the checks
that relate several keys.
"""
import math
from dataclasses import dataclass, field
from typing import Tuple

from agv_common import schema
from agv_common.schema import ParamError, choice, integer, names, numbers, ranged

SimParamError = ParamError     # agv_common's one error class, under this module's historical name
INF = math.inf


def _pos(unit, doc, default, **kw):
    return ranged(unit, 0.0, INF, doc, min_open=True, default=default, **kw)


def _nonneg(unit, doc, default, **kw):
    return ranged(unit, 0.0, INF, doc, default=default, **kw)


def _gray(doc, default):
    return integer("gray level", 0, 255, doc, default=default)


@dataclass(frozen=True)
class RenderParams:
    """Camera image synthesis (render.py)."""
    background_gray: int = _gray("wall and floor behind everything", 140)
    body_gray: int = _gray("robot body cylinder", 70)
    device_gray: int = _gray("device column, tops and spacers", 100)
    white_level: int = _gray("white of the printed markers and faces", 235)
    black_level: int = _gray("black of the printed markers", 25)
    near_plane_m: float = _pos("m", "geometry closer to the camera than this is not drawn", 0.05)
    cull_margin_frac: float = _nonneg("1", "objects missing the image widened by this are skipped", 0.2)
    body_facets: int = integer("1", 6, INF, "polygons approximating the body cylinder", default=24)
    texture_px_per_module: int = integer("texel", 4, INF, "marker bitmap texels per module", default=24)
    diamond_px_per_square: int = integer("texel", 20, INF, "diamond bitmap texels per square", default=120)
    mip_oversample: float = ranged("texel/px", 1.0, INF, "texels per fine image px a face is drawn with",
                                   default=1.0)
    mip_level_ratio: float = ranged("1", 1.1, 2.0, "size ratio of successive pyramid levels", default=1.4142)
    mip_size_step: float = ranged("1", 1.0, 1.2, "drawn texture sizes on a geometric grid this far apart",
                                  min_open=True, default=1.02)
    mip_cache_size: int = integer("1", 1, INF, "resampled sizes kept per texture", default=8)
    supersample: int = integer("1", 1, 8, "faces warped up to this many times finer, then averaged", default=2)
    supersample_budget_px: int = integer("px", 1, INF, "... while the finer region of a face stays below",
                                         default=200000)
    min_view_cos: float = ranged("1", 0.0, 1.0, "faces seen more edge-on than this are culled", max_open=True,
                                 default=0.05)
    distortion_tiles: int = integer("1", 1, 16, "with lens distortion, tiles x tiles pieces per face", default=4)
    min_texture_px: float = _nonneg("px", "a smaller marker bitmap is drawn as its mean gray", 6.0)
    noise_std_gray: float = _nonneg("gray level", "Gaussian sensor noise (noisy renders)", 2.5)
    blur_sigma_px: float = _nonneg("px", "optical blur (Gaussian); 0 = none", 0.0)
    brightness_gain_range: Tuple[float, float] = _pos("1", "per-frame random gain (noisy renders)", (0.92, 1.08),
                                                      components=("lo", "hi"))
    brightness_offset_range: Tuple[float, float] = ranged("gray level", -INF, INF, "per-frame random offset",
                                                          components=("lo", "hi"), default=(-8.0, 8.0))
    noise_bank_margin_px: int = integer("px", 1, INF, "the precomputed noise image is this much larger",
                                        default=64)


@dataclass(frozen=True)
class DriveParams:
    """Low-level wheel controller and ground contact (drive.py)."""
    physics_rate_hz: float = ranged("Hz", 100.0, INF, "fixed integration step = 1 / rate", default=200.0)
    lag_time_constant_s: float = _pos("s", "first-order lag of each wheel's speed controller", 0.08)
    max_wheel_accel_m_s2: float = _pos("m/s^2", "wheel acceleration limit", 0.8)
    cmd_timeout_s: float = _pos("s", "no cmd_vel for this long -> wheels commanded to 0", 0.5)
    wheel_radius_error: Tuple[float, float] = ranged("1", -0.2, 0.2, "true/nominal - 1", components=("left", "right"),
                                                     min_open=True, max_open=True, default=(0.004, -0.003))
    wheel_separation_error: float = ranged("1", -0.2, 0.2, "true/nominal - 1", min_open=True, max_open=True,
                                           default=0.01)
    slip_mean: float = ranged("1", 0.0, 0.5, "mean fraction of wheel travel lost to slip", max_open=True,
                              default=0.005)
    slip_std: float = _nonneg("1", "std of the slip fraction, per slip_correlation_s window", 0.01)
    slip_correlation_s: float = _pos("s", "slip is a first-order (Ornstein-Uhlenbeck) process", 0.5)


@dataclass(frozen=True)
class ServoParams:
    """AX-12A model beyond robot.yaml's servo section (servo.py)."""
    feedback_noise_steps: int = integer("steps", 0, INF, "+- raw steps of random feedback jitter", default=0)


@dataclass(frozen=True)
class HardwareParams:
    """The per-robot hardware node's rates and start-up (hardware node)."""
    ticks_rate_hz: float = _pos("Hz", "wheel_ticks", 50.0)
    angle_rate_hz: float = _pos("Hz", "platform/joint_states (servo: model only)", 50.0)
    state_rate_hz: float = _pos("Hz", "own true state to the world node (wall-clock mode)", 100.0)
    placement_std_xy_m: float = _nonneg("m", "true start = scenario initial_pose + N(0, std)", 0.03)
    placement_std_theta_rad: float = _nonneg("rad", "true start heading std", 0.03)
    seed: int = integer("1", -INF, INF, "all randomness of robot N uses seed * 1000 + N", default=1)
    others_max_extrapolation_s: float = _pos("s", "others' last known state is extrapolated at most this long", 0.5)
    servo: str = choice(("model", "external"), "external: the firmware publishes platform/joint_states",
                        default="model")
    image_encoding: str = choice(("mono8", "bgr8"), "camera image encoding", default="mono8")
    cmd_reject_factor: float = ranged("1", 1.0, INF, "cmd_vel beyond this many times the wheels' reach: rejected",
                                      default=10.0)
    cmd_sources: Tuple[str, ...] = names("nodes allowed on cmd_vel (relative: in the robot's namespace)",
                                         default=("control",))
    override_hold_s: float = _pos("s", "cmd_vel_override has priority this long after its newest message", 0.5)
    opencv_threads: int = integer("1", 0, INF, "cv2.setNumThreads of the node (0: OpenCV's default)", default=1)


@dataclass(frozen=True)
class WorldParams:
    """The world node: clock, OptiTrack, contacts (world node)."""
    real_time_factor: float = ranged("1", -INF, INF, "simulated s per wall s; <= 0 = as fast as possible",
                                     default=1.0)
    clock_step_s: float = _pos("s", "one /clock tick = one lock-step", 0.01)
    vrpn_rate_hz: float = _pos("Hz", "/vrpn_client_node/robotN/pose (at most once per lock-step)", 50.0)
    world_state_rate_hz: float = _pos("Hz", "/sim/world_state to the hardware nodes", 25.0)
    step_timeout_s: float = _pos("s", "wall s to wait for a robot's state before marking it absent", 2.0)
    startup_timeout_s: float = _pos("s", "wall s to wait for all robots before starting the clock", 60.0)
    resend_period_s: float = _pos("s", "while waiting, the current /clock is republished this often", 0.2)
    contact_margin_m: float = ranged("m", -INF, INF, "bodies closer than r_a + r_b + margin are in contact",
                                     default=0.0)
    contact_release_m: float = _nonneg("m", "a contact ends once the gap exceeds margin + this", 0.01)
    robots: Tuple[float, ...] = numbers("robot ids the world waits for; empty = every scenario robot", default=())


@dataclass(frozen=True)
class SimParams:
    render: RenderParams = field(default_factory=RenderParams)
    drive: DriveParams = field(default_factory=DriveParams)
    servo: ServoParams = field(default_factory=ServoParams)
    hardware: HardwareParams = field(default_factory=HardwareParams)
    world: WorldParams = field(default_factory=WorldParams)


def _check(condition, message):
    if not condition:
        raise ParamError(message)


def validate(p):
    """The checks relating several keys (each key's own range is its declaration); raises ParamError."""
    r, d, w = p.render, p.drive, p.world
    _check(r.black_level < r.white_level, "parameter '~render.black_level' must be below '~render.white_level'")
    _check(r.brightness_gain_range[0] <= r.brightness_gain_range[1],
           "parameter '~render.brightness_gain_range' must be [lo, hi] with 0 < lo <= hi")
    _check(r.brightness_offset_range[0] <= r.brightness_offset_range[1],
           "parameter '~render.brightness_offset_range' must be [lo, hi]")
    _check(w.clock_step_s * d.physics_rate_hz >= 1.0 - 1e-9,
           "parameter '~world.clock_step_s' must be >= one physics step (1 / drive.physics_rate_hz)")
    for section, key in (("hardware", "ticks_rate_hz"), ("hardware", "angle_rate_hz"), ("world", "vrpn_rate_hz")):
        _check(getattr(getattr(p, section), key) * w.clock_step_s <= 1.0 + 1e-9,   # at most one message per lock-step
               "parameter '~%s.%s' must be <= 1 / world.clock_step_s" % (section, key))
    return p


def sim_params_from_dict(d):
    """Build and validate SimParams from the ``sim.yaml`` dict (sections render, drive, ...)."""
    return validate(schema.read(SimParams, d))
