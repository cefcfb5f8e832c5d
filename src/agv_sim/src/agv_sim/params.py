"""The simulator's parameters (``config/sim.yaml``) as validated dataclasses (no ROS).

Every number of the simulator lives in ``config/sim.yaml``; the defaults here are the same values
so that tools and tests can build the models without a file. A wrong value raises
``SimParamError`` naming the key. Units are in the field names.
"""
from dataclasses import dataclass, field, fields
from typing import Tuple

from agv_common import schema


class SimParamError(schema.ParamError):
    """A simulator parameter is missing or invalid; the message names the key."""


@dataclass(frozen=True)
class RenderParams:
    """Camera image synthesis (render.py)."""
    background_gray: int = 140          # wall and floor behind everything, gray level 0..255
    body_gray: int = 70                 # robot body cylinder
    device_gray: int = 100              # device column, tops and spacers
    white_level: int = 235              # white of the printed markers and faces
    black_level: int = 25               # black of the printed markers
    near_plane_m: float = 0.05          # geometry closer to the camera than this is not drawn
    cull_margin_frac: float = 0.2       # objects whose bounding sphere misses the image widened by this are skipped
    body_facets: int = 24               # polygons approximating the body cylinder
    texture_px_per_module: int = 24     # marker bitmap resolution (texels per module) before resampling
    diamond_px_per_square: int = 120    # diamond bitmap resolution (texels per square) before resampling
    mip_oversample: float = 1.0         # texels per (fine) image px a face is drawn with (1 = exact edges)
    mip_level_ratio: float = 1.4142     # size ratio of successive levels of the pyramid resampled from
    mip_size_step: float = 1.02         # drawn texture sizes are rounded to a geometric grid this far apart
    mip_cache_size: int = 8             # resampled sizes kept per texture
    supersample: int = 2                # faces are warped up to this many times finer, then area-averaged
    supersample_budget_px: int = 200000  # ... as long as the finer region of one face stays below this
    min_view_cos: float = 0.05          # faces seen more edge-on than this are culled
    distortion_tiles: int = 4           # with lens distortion, each face is warped as tiles x tiles pieces
    min_texture_px: float = 6.0         # a marker bitmap smaller than this on screen is drawn as its mean gray
    noise_std_gray: float = 2.5         # Gaussian sensor noise, gray levels (noisy renders only)
    blur_sigma_px: float = 0.0          # optical blur (Gaussian), px; 0 = none
    brightness_gain_range: Tuple[float, float] = (0.92, 1.08)   # per-frame random gain (noisy renders)
    brightness_offset_range: Tuple[float, float] = (-8.0, 8.0)  # per-frame random offset, gray levels
    noise_bank_margin_px: int = 64      # the precomputed noise image is this much larger than a frame


@dataclass(frozen=True)
class DriveParams:
    """Low-level wheel controller and ground contact (drive.py)."""
    physics_rate_hz: float = 200.0      # fixed integration step = 1 / rate
    lag_time_constant_s: float = 0.08   # first-order lag of each wheel's speed controller
    max_wheel_accel_m_s2: float = 0.8   # wheel acceleration limit
    cmd_timeout_s: float = 0.5          # no cmd_vel for this long -> wheels commanded to 0
    wheel_radius_error: Tuple[float, float] = (0.004, -0.003)   # true/nominal - 1, (left, right)
    wheel_separation_error: float = 0.01        # true/nominal - 1
    slip_mean: float = 0.005            # mean fraction of wheel travel lost to slip
    slip_std: float = 0.01              # std of the slip fraction, per slip_correlation_s window
    slip_correlation_s: float = 0.5     # slip is a first-order (Ornstein-Uhlenbeck) process


@dataclass(frozen=True)
class ServoParams:
    """AX-12A model beyond robot.yaml's servo section (servo.py)."""
    feedback_noise_steps: int = 0       # +- raw steps of random feedback jitter (0 = exact quantization)


@dataclass(frozen=True)
class HardwareParams:
    """The per-robot hardware node's rates and start-up (hardware node)."""
    ticks_rate_hz: float = 50.0         # wheel_ticks
    angle_rate_hz: float = 50.0         # platform/joint_states (servo: model only)
    state_rate_hz: float = 100.0        # own true state to the world node (wall-clock mode)
    placement_std_xy_m: float = 0.03    # true start = scenario initial_pose + N(0, std)
    placement_std_theta_rad: float = 0.03
    seed: int = 1                       # all randomness of robot N uses seed * 1000 + N
    others_max_extrapolation_s: float = 0.5   # others' last known state is extrapolated at most this long
    servo: str = "model"                # model | external (real firmware publishes platform/joint_states)
    image_encoding: str = "mono8"       # mono8 | bgr8
    cmd_reject_factor: float = 10.0     # cmd_vel beyond this many times the wheels' reach is malformed: rejected
    cmd_sources: Tuple[str, ...] = ("control",)   # nodes allowed on cmd_vel (relative: in the robot's namespace)
    override_hold_s: float = 0.5        # cmd_vel_override has priority this long after its newest message
    opencv_threads: int = 1             # cv2.setNumThreads of the node (rendering); 1: no spin-waiting pool threads


@dataclass(frozen=True)
class WorldParams:
    """The world node: clock, OptiTrack, contacts (world node)."""
    real_time_factor: float = 1.0       # simulated s per wall s; <= 0 = as fast as possible
    clock_step_s: float = 0.01          # one /clock tick = one lock-step (100 Hz); physics substeps at physics_rate_hz
    vrpn_rate_hz: float = 50.0          # /vrpn_client_node/robotN/pose (at most once per lock-step)
    world_state_rate_hz: float = 25.0   # /sim/world_state to the hardware nodes (at once when a contact pushes)
    step_timeout_s: float = 2.0         # wall s to wait for a robot's state before marking it absent
    startup_timeout_s: float = 60.0     # wall s to wait for all robots before starting the clock
    resend_period_s: float = 0.2        # while waiting, the current /clock is republished this often
    contact_margin_m: float = 0.0       # bodies closer than r_a + r_b + margin are in contact
    contact_release_m: float = 0.01     # a contact ends once the gap exceeds margin + this (hysteresis)
    robots: Tuple[float, ...] = ()      # robot ids the world waits for; empty = every scenario robot


@dataclass(frozen=True)
class SimParams:
    render: RenderParams = field(default_factory=RenderParams)
    drive: DriveParams = field(default_factory=DriveParams)
    servo: ServoParams = field(default_factory=ServoParams)
    hardware: HardwareParams = field(default_factory=HardwareParams)
    world: WorldParams = field(default_factory=WorldParams)


def _convert(section, key, default, value):
    where = "%s.%s" % (section, key)
    try:
        if isinstance(default, tuple) and default and isinstance(default[0], str):   # a list of names, any length
            if isinstance(value, str):
                raise ValueError
            return tuple(str(v) for v in value)
        if isinstance(default, tuple):
            value = tuple(float(v) for v in value)
            if default and len(value) != len(default):
                raise ValueError
            return value
        if isinstance(default, str):
            return str(value)
        if isinstance(default, bool):
            return bool(value)
        if isinstance(default, int):
            if float(value) != int(float(value)):
                raise ValueError
            return int(float(value))
        return float(value)
    except (TypeError, ValueError) as err:
        raise SimParamError("parameter '%s' has the wrong type or length: %r" % (where, value)) from err


def _section(cls, name, d):
    if d is None:
        d = {}
    if not isinstance(d, dict):
        raise SimParamError("parameter '%s' must be a mapping" % name)
    schema.reject_unknown(d, {f.name: None for f in fields(cls)}, "~%s." % name, SimParamError)
    default = cls()
    values = {k: _convert(name, k, getattr(default, k), v) for k, v in d.items()}
    return cls(**values)


def _check(condition, message):
    if not condition:
        raise SimParamError(message)


def validate(p):
    """Range checks; raises SimParamError naming the key."""
    r, d, h, w = p.render, p.drive, p.hardware, p.world
    for key in ("background_gray", "body_gray", "device_gray", "white_level", "black_level"):
        _check(0 <= getattr(r, key) <= 255, "parameter 'render.%s' must be in 0..255" % key)
    _check(r.black_level < r.white_level, "parameter 'render.black_level' must be below 'render.white_level'")
    _check(r.near_plane_m > 0.0, "parameter 'render.near_plane_m' must be > 0")
    _check(r.cull_margin_frac >= 0.0, "parameter 'render.cull_margin_frac' must be >= 0")
    _check(r.body_facets >= 6, "parameter 'render.body_facets' must be >= 6")
    _check(r.texture_px_per_module >= 4, "parameter 'render.texture_px_per_module' must be >= 4")
    _check(r.diamond_px_per_square >= 20, "parameter 'render.diamond_px_per_square' must be >= 20")
    _check(1 <= r.supersample <= 8, "parameter 'render.supersample' must be in 1..8")
    _check(r.supersample_budget_px >= 1, "parameter 'render.supersample_budget_px' must be >= 1")
    _check(1.1 <= r.mip_level_ratio <= 2.0, "parameter 'render.mip_level_ratio' must be in [1.1, 2]")
    _check(r.mip_oversample >= 1.0, "parameter 'render.mip_oversample' must be >= 1")
    _check(1.0 < r.mip_size_step <= 1.2, "parameter 'render.mip_size_step' must be in (1, 1.2]")
    _check(r.mip_cache_size >= 1, "parameter 'render.mip_cache_size' must be >= 1")
    _check(1 <= r.distortion_tiles <= 16, "parameter 'render.distortion_tiles' must be in 1..16")
    _check(r.min_texture_px >= 0.0, "parameter 'render.min_texture_px' must be >= 0")
    _check(0.0 <= r.min_view_cos < 1.0, "parameter 'render.min_view_cos' must be in [0, 1)")
    _check(r.noise_std_gray >= 0.0 and r.blur_sigma_px >= 0.0, "render noise and blur must be >= 0")
    _check(0.0 < r.brightness_gain_range[0] <= r.brightness_gain_range[1],
           "parameter 'render.brightness_gain_range' must be [lo, hi] with 0 < lo <= hi")
    _check(r.brightness_offset_range[0] <= r.brightness_offset_range[1],
           "parameter 'render.brightness_offset_range' must be [lo, hi]")
    _check(r.noise_bank_margin_px >= 1, "parameter 'render.noise_bank_margin_px' must be >= 1")
    for key in ("physics_rate_hz", "lag_time_constant_s", "max_wheel_accel_m_s2", "cmd_timeout_s",
                "slip_correlation_s"):
        _check(getattr(d, key) > 0.0, "parameter 'drive.%s' must be > 0" % key)
    _check(d.slip_std >= 0.0 and 0.0 <= d.slip_mean < 0.5, "drive slip must have std >= 0 and 0 <= mean < 0.5")
    _check(all(abs(e) < 0.2 for e in d.wheel_radius_error) and abs(d.wheel_separation_error) < 0.2,
           "drive radius/separation errors must be fractions below 0.2")
    _check(p.servo.feedback_noise_steps >= 0, "parameter 'servo.feedback_noise_steps' must be >= 0")
    for key in ("ticks_rate_hz", "angle_rate_hz", "state_rate_hz", "others_max_extrapolation_s"):
        _check(getattr(h, key) > 0.0, "parameter 'hardware.%s' must be > 0" % key)
    _check(h.placement_std_xy_m >= 0.0 and h.placement_std_theta_rad >= 0.0, "placement std must be >= 0")
    _check(h.servo in ("model", "external"), "parameter 'hardware.servo' must be 'model' or 'external'")
    _check(h.image_encoding in ("mono8", "bgr8"), "parameter 'hardware.image_encoding' must be mono8 or bgr8")
    _check(h.opencv_threads >= 0, "parameter 'hardware.opencv_threads' must be >= 0 (0: OpenCV's default)")
    _check(h.cmd_reject_factor >= 1.0, "parameter 'hardware.cmd_reject_factor' must be >= 1")
    _check(all(isinstance(n, str) and n for n in h.cmd_sources),
           "parameter 'hardware.cmd_sources' must be a list of node names")
    _check(h.override_hold_s > 0.0, "parameter 'hardware.override_hold_s' must be > 0")
    for key in ("clock_step_s", "vrpn_rate_hz", "world_state_rate_hz", "step_timeout_s", "startup_timeout_s",
                "resend_period_s"):
        _check(getattr(w, key) > 0.0, "parameter 'world.%s' must be > 0" % key)
    _check(w.contact_release_m >= 0.0, "parameter 'world.contact_release_m' must be >= 0")
    _check(w.clock_step_s * d.physics_rate_hz >= 1.0 - 1e-9,
           "parameter 'world.clock_step_s' must be >= one physics step (1 / drive.physics_rate_hz)")
    for section, key in (("hardware", "ticks_rate_hz"), ("hardware", "angle_rate_hz"), ("world", "vrpn_rate_hz")):
        _check(getattr(getattr(p, section), key) * w.clock_step_s <= 1.0 + 1e-9,   # at most one message per lock-step
               "parameter '%s.%s' must be <= 1 / world.clock_step_s" % (section, key))
    _check(d.physics_rate_hz >= 100.0, "parameter 'drive.physics_rate_hz' must be >= 100")
    return p


def sim_params_from_dict(d):
    """Build and validate SimParams from the ``sim.yaml`` dict (sections render, drive, ...)."""
    d = d or {}
    if not isinstance(d, dict):
        raise SimParamError("sim parameters must be a mapping")
    sections = {"render": RenderParams, "drive": DriveParams, "servo": ServoParams,
                "hardware": HardwareParams, "world": WorldParams}
    schema.reject_unknown(d, dict.fromkeys(sections), "~", SimParamError)
    return validate(SimParams(**{name: _section(cls, name, d.get(name)) for name, cls in sections.items()}))
