"""Plausibility rules for every node's input: finite is not enough (issue 20), no ROS.

Each bound comes from one source: the robot description (``config.RobotHardware``: servo joint
limits, drive speed limits, camera size) and the scenario (``config.Scenario``: the arena), plus
the few tolerances of ``Tolerances`` (a node may override them with its private parameter
``~plausibility``, a dict of the same keys). A check returns None when the input is plausible,
otherwise a short reason key (the counter name) and a detail for the log; ``Rejections`` counts
the reasons and throttles the log lines. A rejected input is dropped: the node keeps what it had.

Reasons: ``stamp_future``, ``stamp_old``, ``outside_arena``, ``bad_quaternion``,
``outside_servo_range``, ``too_large``, ``wrong_source``, ``accel_limited``.

Readings from the node's near future (``FutureHold``): a loaded node's /clock lags the publisher's
(the clock is itself a message; in simulation it was measured up to 0.06 s behind the stamps of
the simulator's joint states and ticks). A reading stamped beyond ``future_tolerance_s`` but
within ``future_hold_s`` is therefore not refused but held, and processed when the node's clock
reaches it (minus the tolerance): the node never acts on data from its future (so a forged stamp
cannot put the real readings out of order), and a late clock costs latency, not data.
"""
import math
from dataclasses import dataclass, fields

from agv_common.config import ConfigError

STAMP_FUTURE = "stamp_future"
STAMP_OLD = "stamp_old"
OUTSIDE_ARENA = "outside_arena"
BAD_QUATERNION = "bad_quaternion"
OUTSIDE_SERVO_RANGE = "outside_servo_range"
TOO_LARGE = "too_large"
WRONG_SOURCE = "wrong_source"
ACCEL_LIMITED = "accel_limited"


class PlausibilityError(ConfigError):
    """A tolerance parameter is invalid; the message names the key."""


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of the rules (the defaults are the documented parameter defaults).

    future_tolerance_s: how far (s) a stamp may lie ahead of the receiving node's clock: the
      spread of the clock between nodes (in a loaded simulation a node's /clock lags the
      publisher's by 2-3 lock-steps, measured: 0.03 s at the 100 Hz clock, 0.04 s at agv_sim's 50 Hz)
      and NTP/chrony offsets between hosts; at most one control period (0.05 s at 20 Hz), so a
      forged future stamp costs at most two real encoder readings and cannot outlive the real data.
    max_age_s: how old (s) a stamped input may be on arrival (latency of landmark fixes is
      20-100 ms; the EKF keeps 1 s of history).
    arena_margin_m: a pose up to this far (m) outside the arena's walls is still plausible
      (estimation error near a wall, the robot's footprint); beyond, it is refused.
    quaternion_norm_tolerance: |‖q‖ - 1| allowed (a zero or unnormalised quaternion has no heading).
    max_tilt_rad: a planar robot's orientation may tilt this much from upright (roll/pitch).
    max_image_pixels_factor: an image may have at most this many times the camera's pixel count.
    max_array_length: observations/detections per message (a real frame has < 50 of each).
    future_hold_s: a reading stamped up to this far (s) ahead of the node's clock is held until the
      clock reaches it (``FutureHold``; used where readings form an ordered stream: the EKF's ticks
      and servo feedback); beyond it refused as stamp_future. About 4x a loaded node's /clock lag
      (0.06 s measured in simulation); it bounds how long (and how many) readings are kept.
    """
    future_tolerance_s: float = 0.05
    max_age_s: float = 1.0
    arena_margin_m: float = 0.5
    quaternion_norm_tolerance: float = 0.01
    max_tilt_rad: float = 0.2
    max_image_pixels_factor: float = 1.0
    max_array_length: int = 200
    future_hold_s: float = 0.25


def tolerances_from_dict(d):
    """Tolerances from a (possibly partial) dict of the same keys; PlausibilityError naming a bad key."""
    d = d or {}
    if not isinstance(d, dict):
        raise PlausibilityError("parameter '~plausibility' must be a dict, got %r" % (d,))
    names = {f.name for f in fields(Tolerances)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise PlausibilityError("unknown '~plausibility' keys %s (known: %s)" % (unknown, sorted(names)))
    values = {}
    for key, value in d.items():
        try:
            number = float(value)
        except (TypeError, ValueError) as err:
            raise PlausibilityError("'~plausibility/%s' must be a number, got %r" % (key, value)) from err
        if not math.isfinite(number) or number < 0.0:
            raise PlausibilityError("'~plausibility/%s' must be a finite number >= 0, got %r" % (key, value))
        values[key] = int(number) if key == "max_array_length" else number
    return Tolerances(**values)


@dataclass(frozen=True)
class Bounds:
    """Physical bounds of one robot's inputs (``bounds_from``); angles in rad, speeds in m/s, rad/s."""
    x_range_m: tuple
    y_range_m: tuple
    platform_range_rad: tuple
    max_v_m_s: float
    max_omega_rad_s: float
    max_image_pixels: int
    tolerances: Tolerances
    max_wheel_accel_m_s2: float = math.inf
    wheel_separation_m: float = 1.0


def bounds_from(robot, scenario, tolerances=None):
    """Bounds from ``robot`` (config.RobotHardware) and ``scenario`` (config.Scenario or None: no arena check).

    Platform angle: the servo joint limits plus one raw step (feedback quantisation). Commands: the
    drive's v and omega limits (robot.yaml), and never more than the wheels reach.
    """
    tol = tolerances or Tolerances()
    servo, drive = robot.servo, robot.drive
    step = servo.rad_per_step
    platform = (math.radians(servo.min_angle_deg) - step, math.radians(servo.max_angle_deg) + step)
    wheels_omega = 2.0 * drive.max_wheel_speed_m_s / drive.wheel_separation_m
    if scenario is None:
        x_range, y_range = (-math.inf, math.inf), (-math.inf, math.inf)
    else:
        a, m = scenario.arena, tol.arena_margin_m
        x_range, y_range = (a.x_min - m, a.x_max + m), (a.y_min - m, max(a.y_max, a.wall_y) + m)
    pixels = int(tol.max_image_pixels_factor * robot.camera.width_px * robot.camera.height_px)
    return Bounds(x_range, y_range, platform, min(drive.max_v_m_s, drive.max_wheel_speed_m_s),
                  min(drive.max_omega_rad_s, wheels_omega), pixels, tol, drive.max_wheel_accel_m_s2,
                  drive.wheel_separation_m)


# ----------------------------------------------------------------------------- checks

def stamp_problem(stamp_s, now_s, tolerances):
    """(reason, detail) when ``stamp_s`` is beyond the future tolerance or older than the age limit of ``now_s``."""
    ahead = stamp_s - now_s
    if ahead > tolerances.future_tolerance_s:
        return STAMP_FUTURE, "stamp %.3f is %.3f s ahead of the clock (tolerance %.3f s)" % (
            stamp_s, ahead, tolerances.future_tolerance_s)
    if -ahead > tolerances.max_age_s:
        return STAMP_OLD, "stamp %.3f is %.3f s old (limit %.3f s)" % (stamp_s, -ahead, tolerances.max_age_s)
    return None


def position_problem(x_m, y_m, bounds):
    """(reason, detail) when (x, y) is outside the arena plus its margin."""
    (x0, x1), (y0, y1) = bounds.x_range_m, bounds.y_range_m
    if x0 <= x_m <= x1 and y0 <= y_m <= y1:
        return None
    return OUTSIDE_ARENA, "(%.3g, %.3g) m outside the arena plus margin x [%.2f, %.2f], y [%.2f, %.2f]" % (
        x_m, y_m, x0, x1, y0, y1)


def quaternion_problem(x, y, z, w, tolerances):
    """(reason, detail) when (x, y, z, w) is not a unit quaternion of a nearly upright orientation."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or abs(norm - 1.0) > tolerances.quaternion_norm_tolerance:
        return BAD_QUATERNION, "norm %.4g, not 1 (a zero quaternion has no heading)" % norm
    # tilt of the body z axis from vertical: cos(tilt) = 1 - 2 (x^2 + y^2) for a unit quaternion
    tilt = math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y) / (norm * norm))))
    if tilt > tolerances.max_tilt_rad:
        return BAD_QUATERNION, "tilted %.1f deg from upright (limit %.1f deg)" % (
            math.degrees(tilt), math.degrees(tolerances.max_tilt_rad))
    return None


def platform_angle_problem(theta_p_rad, bounds):
    """(reason, detail) when a platform angle is outside the servo's joint limits."""
    lo, hi = bounds.platform_range_rad
    if lo <= theta_p_rad <= hi:
        return None
    return OUTSIDE_SERVO_RANGE, "platform angle %.4g rad outside the servo range [%.3f, %.3f]" % (theta_p_rad, lo, hi)


def size_problem(count, limit, what):
    """(reason, detail) when ``count`` items of ``what`` exceed ``limit``."""
    if count <= limit:
        return None
    return TOO_LARGE, "%d %s in one message, limit %d" % (count, what, limit)


def image_problem(width_px, height_px, bounds):
    """(reason, detail) when an image has more pixels than the camera (times the tolerance factor)."""
    return size_problem(int(width_px) * int(height_px), bounds.max_image_pixels, "pixels")


def clamp_command(v_m_s, omega_rad_s, bounds):
    """(v, omega, clamped) with each component limited to the drive's limits."""
    v = min(max(v_m_s, -bounds.max_v_m_s), bounds.max_v_m_s)
    w = min(max(omega_rad_s, -bounds.max_omega_rad_s), bounds.max_omega_rad_s)
    return v, w, (v != v_m_s or w != omega_rad_s)


def limit_acceleration(v_m_s, omega_rad_s, previous, dt_s, bounds):
    """(v, omega, limited): the command (v, omega) moved from ``previous`` (v, omega) by at most what
    the wheels reach in ``dt_s`` at the drive's acceleration limit (each wheel's rim speed changes by
    at most max_wheel_accel_m_s2 * dt_s; both wheels scaled by one factor, so the command's curvature
    is kept). ``previous`` None or ``dt_s`` <= 0: no limit."""
    if previous is None or not dt_s > 0.0 or not math.isfinite(bounds.max_wheel_accel_m_s2):
        return v_m_s, omega_rad_s, False
    half = 0.5 * bounds.wheel_separation_m
    dv, dw = v_m_s - previous[0], omega_rad_s - previous[1]
    largest = max(abs(dv - dw * half), abs(dv + dw * half))   # rim speed change of the busier wheel, m/s
    allowed = bounds.max_wheel_accel_m_s2 * dt_s
    if largest <= allowed:
        return v_m_s, omega_rad_s, False
    k = allowed / largest
    return previous[0] + k * dv, previous[1] + k * dw, True


def source_problem(caller, sources):
    """(reason, detail) when ``caller`` (a publisher's node name) is not one of ``sources`` (empty: any)."""
    if not sources or caller in sources:
        return None
    return WRONG_SOURCE, "publisher %r is not %s" % (caller, sorted(sources))


def resolve_names(names, namespace):
    """Absolute node names of ``names``: relative ones are in the robot's ``namespace`` (e.g. '/robot1/')."""
    ns = "/" + namespace.strip("/") + "/" if namespace.strip("/") else "/"
    return tuple(n if n.startswith("/") else ns + n for n in names)


def pop_publishers(private, key, namespace):
    """The absolute node names allowed to publish an input, from the node's private parameter ``key``
    (a list of node names, relative ones in the robot's ``namespace``; absent or [] = any publisher),
    taken out of the dict ``private`` like ``~plausibility``. Raises ValueError naming the key."""
    names = private.pop(key, []) if isinstance(private, dict) else []
    if not isinstance(names, (list, tuple)) or not all(isinstance(n, str) and n.strip() for n in names):
        raise ValueError("parameter '~%s' must be a list of node names ([] = any), got %r" % (key, names))
    return frozenset(resolve_names(names, namespace))


class FutureHold:
    """Readings stamped ahead of the node's clock, held until the clock has passed them (module doc).

    ``offer(stamp_s, now_s, item)`` returns (now, problem): ``now`` True when the item is to be
    processed at once (at most ``future_tolerance_s`` ahead and nothing held before it, so the
    stream stays in stamp order), False when it is held; ``problem`` when it is refused
    (beyond ``future_hold_s``, older than ``max_age_s``, or ``max_items`` already held).
    ``due(now_s)`` returns the held items whose stamp the clock has passed, in stamp order (call it
    before each new reading and on a timer).
    A forged reading within the hold is processed at its stamp among the real ones: it costs what
    one glitched reading costs, and never makes the real readings before it out of order.
    """

    def __init__(self, tolerances, max_items=100):
        self.tolerances, self.max_items = tolerances, int(max_items)
        self._held = []   # [(stamp_s, seq, item)] sorted
        self._seq = 0

    def __len__(self):
        return len(self._held)

    def due(self, now_s):
        n = 0
        while n < len(self._held) and self._held[n][0] < now_s:
            n += 1
        ready, self._held = [item for _, _, item in self._held[:n]], self._held[n:]
        return ready

    def offer(self, stamp_s, now_s, item):
        ahead = stamp_s - now_s
        if -ahead > self.tolerances.max_age_s:
            return False, stamp_problem(stamp_s, now_s, self.tolerances)
        if ahead <= self.tolerances.future_tolerance_s and not (self._held and self._held[0][0] <= stamp_s):
            return True, None
        if ahead > self.tolerances.future_hold_s:
            return False, (STAMP_FUTURE, "stamp %.3f is %.3f s ahead of the clock (held up to %.3f s)" % (
                stamp_s, ahead, self.tolerances.future_hold_s))
        if len(self._held) >= self.max_items:
            return False, (TOO_LARGE, "%d readings already held for the clock to reach them" % len(self._held))
        self._seq += 1
        self._held.append((float(stamp_s), self._seq, item))
        self._held.sort(key=lambda h: h[:2])
        return False, None


# ----------------------------------------------------------------------------- counting

class Rejections:
    """Counts rejected inputs by ``topic/reason`` and logs each key at most once per ``throttle_s``.

    ``log(text)`` writes a warning, ``clock()`` is a monotonic clock in s (wall time: it also runs
    while simulated time stands still).
    """

    def __init__(self, log, clock, throttle_s=5.0):
        self.log, self.clock, self.throttle_s = log, clock, float(throttle_s)
        self.counts = {}
        self._logged = {}

    def reject(self, topic, reason, detail=""):
        key = "%s/%s" % (topic, reason)
        self.counts[key] = self.counts.get(key, 0) + 1
        now = self.clock()
        if now - self._logged.get(key, -math.inf) >= self.throttle_s:
            self._logged[key] = now
            self.log("rejected %s: %s (%s; %d so far)" % (topic, reason, detail, self.counts[key]))

    def check(self, topic, problem):
        """Count and log ``problem`` (a check's result); True when the input passed."""
        if problem is None:
            return True
        self.reject(topic, *problem)
        return False

    def total(self):
        return sum(self.counts.values())
