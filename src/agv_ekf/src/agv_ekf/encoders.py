"""From cumulative wheel ticks to encoder measurements [v, omega] (SPEC Eqs. 37-43), with checks.

Each reading after the first yields the mean speeds over the interval since the previous one.
Readings that are not finite, not later than the previous one, or whose step no wheel can make
are rejected and counted (``counters``); the filter only ever sees checked intervals.

Acceleration (``ACCEL``, issue 20): a step whose wheel speed differs from the previous interval's
by more than the drive's acceleration limit allows (``models.max_tick_deviation``: margin times
max_wheel_accel over the time between the two intervals' centres, plus the quantisation slack and
the stamp jitter at the previous speed) is refused. The reference reading is then kept for one
reading: a single glitched reading (counts off by a few ticks, below the jump limit) costs one
rejection and its interval is covered by the next one, measured from the last good reading over
two periods; when the next reading disagrees too, the counters really moved (a reset, a wheel
lifted and spun) and the reference restarts at it.
"""
import math
import numbers
from dataclasses import dataclass
from typing import Optional

from agv_ekf.models import body_velocity, max_tick_deviation, max_tick_step, tick_delta, wheel_angular_speed

FIRST = "first"
OK = "ok"
NONFINITE = "nonfinite"
OUT_OF_ORDER = "out_of_order"
JUMP = "jump"
ACCEL = "accel"
HELD = "held"                 # stamped ahead of the node's clock: processed when the clock has passed it
IMPLAUSIBLE = "implausible"   # refused before conversion (agv_common.plausibility: stamp window), counted by the caller
REJECTIONS = (NONFINITE, OUT_OF_ORDER, JUMP, ACCEL, IMPLAUSIBLE)


@dataclass(frozen=True)
class EncoderInterval:
    """Mean body speeds over [t_start_s, t_end_s]: v (m/s), omega (rad/s) (Eqs. 37-42)."""
    t_start_s: float
    t_end_s: float
    v_m_s: float
    omega_rad_s: float

    @property
    def dt_s(self):
        return self.t_end_s - self.t_start_s


@dataclass(frozen=True)
class TickResult:
    status: str
    interval: Optional[EncoderInterval] = None
    detail: str = ""


class TickConverter:
    """Turns a stream of (stamp, left, right) cumulative int32 ticks into EncoderIntervals."""

    def __init__(self, drive, jump_margin, jump_slack_ticks, stamp_jitter_s=0.0):
        self.drive = drive
        self.jump_margin = jump_margin
        self.jump_slack_ticks = jump_slack_ticks
        self.stamp_jitter_s = stamp_jitter_s
        self.counters = {"ticks_accepted": 0}
        self.counters.update({"ticks_rejected_" + name: 0 for name in (NONFINITE, OUT_OF_ORDER, JUMP, ACCEL)})
        self._last = None     # (t_s, left, right) of the reference reading
        self._speed = None    # (centre time s, left ticks/s, right ticks/s) of the last accepted interval
        self._suspect = False  # the previous reading was refused for its acceleration (module doc)

    def reset(self):
        """Forget the reference reading (the next one starts a new interval chain)."""
        self._last = None
        self._speed = None
        self._suspect = False

    def push(self, t_s, left, right):
        """Add one reading; returns a TickResult (status OK carries the interval)."""
        result = self._check(t_s, left, right)
        if result.status == OK:
            self.counters["ticks_accepted"] += 1
        elif result.status in REJECTIONS:
            self.counters["ticks_rejected_" + result.status] += 1
        return result

    def _check(self, t_s, left, right):
        if not _finite(t_s) or not _integral(left) or not _integral(right):
            return TickResult(NONFINITE, detail="stamp %r, ticks %r, %r" % (t_s, left, right))
        if self._last is None:
            self._last = (t_s, int(left), int(right))
            return TickResult(FIRST)
        t0, left0, right0 = self._last
        dt = t_s - t0
        if dt <= 0.0:
            return TickResult(OUT_OF_ORDER, detail="stamp %.6f not after %.6f" % (t_s, t0))
        d_left, d_right = tick_delta(left0, left), tick_delta(right0, right)
        limit = max_tick_step(self.drive, dt, self.jump_margin, self.jump_slack_ticks)
        if abs(d_left) > limit or abs(d_right) > limit:
            self._last, self._speed, self._suspect = (t_s, int(left), int(right)), None, False
            return TickResult(JUMP, detail="steps %d, %d ticks in %.3f s exceed %.1f" % (d_left, d_right, dt, limit))
        centre = t0 + 0.5 * dt
        if self._speed is not None:
            t_prev, s_left, s_right = self._speed
            allowed = max_tick_deviation(self.drive, dt, centre - t_prev, max(abs(s_left), abs(s_right)),
                                         self.jump_margin, self.jump_slack_ticks, self.stamp_jitter_s)
            off = max(abs(d_left - s_left * dt), abs(d_right - s_right * dt))
            if off > allowed:
                if self._suspect:   # twice in a row: the counters moved, restart at this reading
                    self._last, self._speed, self._suspect = (t_s, int(left), int(right)), None, False
                else:
                    self._suspect = True
                return TickResult(ACCEL, detail="steps %d, %d ticks in %.3f s are %.1f ticks off the previous "
                                  "speed, the acceleration limit allows %.1f" % (d_left, d_right, dt, off, allowed))
        self._last, self._suspect = (t_s, int(left), int(right)), False
        self._speed = (centre, d_left / dt, d_right / dt)
        n = self.drive.ticks_per_revolution
        v, omega = body_velocity(wheel_angular_speed(d_left, n, dt), wheel_angular_speed(d_right, n, dt),
                                 self.drive.wheel_radius_m, self.drive.wheel_separation_m)
        return TickResult(OK, EncoderInterval(t0, t_s, v, omega))


def _finite(value):
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _integral(value):
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) and -2 ** 31 <= value < 2 ** 31
