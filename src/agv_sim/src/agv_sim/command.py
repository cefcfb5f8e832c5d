"""Which velocity command the drive obeys: one source, an operator override, the drive's limits (no ROS).

ROS 1 lets any node publish on ``cmd_vel`` (issue 20: a second publisher at 3.9 m/s, 30 rad/s drove a
robot into the wall). ``CommandMux`` takes

- ``cmd_vel`` only from the robot's own control node (``sources``: the publishers' caller ids, the
  ROS node names; empty = any publisher, for a simulator driven directly by a test);
  any other publisher's commands are refused and counted (``cmd_vel/wrong_source``);
- ``cmd_vel_override`` (the operator's mux input, any publisher) with priority: while its newest
  message is younger than ``override_hold_s``, ``cmd_vel`` is not applied (``cmd_vel/overridden``);
  after that the control node's next command takes over again;
- non-finite commands and commands beyond ``reject_factor`` times the wheels' reach are malformed
  (refused, the previous command holds); every other command is clamped to the drive's v and omega
  limits of robot.yaml (``agv_common.plausibility.clamp_command``), counted as ``clamped``;
- then ramped to the drive's acceleration limit (robot.yaml ``drive.max_wheel_accel_m_s2``,
  ``plausibility.limit_acceleration``): from the previous applied command, each wheel's rim speed
  changes by at most the limit times the drive time since that command (counted ``accel_limited``).
  Clamped and ramped commands are applied (counted, logged at DEBUG: a controller asking for full
  speed is normal); refused ones are not (counted, WARN).
"""
from dataclasses import dataclass
from typing import Optional

from agv_common import plausibility

from agv_sim.hardware import cmd_vel_problem

CONTROL, OVERRIDE = "cmd_vel", "cmd_vel_override"
WRONG_SOURCE, OVERRIDDEN, MALFORMED, CLAMPED = "wrong_source", "overridden", "malformed", "clamped"
ACCEL_LIMITED = plausibility.ACCEL_LIMITED
MODIFIED = (CLAMPED, ACCEL_LIMITED)   # applied, but changed to the drive's limits


@dataclass(frozen=True)
class Decision:
    """What to do with one command: ``apply`` it as (v, omega), or not, and which counter (reason) it adds to."""
    apply: bool
    v_m_s: float = 0.0
    omega_rad_s: float = 0.0
    reason: Optional[str] = None
    detail: str = ""


class CommandMux:
    """``sources``: absolute node names allowed on cmd_vel (empty: any); ``bounds``: plausibility.Bounds;
    ``drive``: config.Drive; times in s of one monotonic clock."""

    def __init__(self, sources, bounds, drive, reject_factor, override_hold_s):
        self.sources = frozenset(sources)
        self.bounds, self.drive = bounds, drive
        self.reject_factor, self.override_hold_s = float(reject_factor), float(override_hold_s)
        self.override_s = None     # time of the newest override command
        self.override_callers = set()
        self.applied = None        # (v, omega, drive time s) of the newest applied command

    def overriding(self, now_s):
        return self.override_s is not None and now_s - self.override_s < self.override_hold_s

    def decide(self, topic, caller, v_m_s, omega_rad_s, now_s, drive_time_s=None):
        """Decision for a command (v m/s, omega rad/s) from ``caller`` on ``topic`` (CONTROL or OVERRIDE);
        ``drive_time_s``: the drive's clock (simulated time), None: no acceleration ramp."""
        if topic == CONTROL and self.sources and caller not in self.sources:
            return Decision(False, reason=WRONG_SOURCE,
                            detail="publisher %r is not %s" % (caller, sorted(self.sources)))
        why = cmd_vel_problem(v_m_s, omega_rad_s, self.drive, self.reject_factor)
        if why is not None:
            return Decision(False, reason=MALFORMED, detail=why)
        if topic == OVERRIDE:
            self.override_s = now_s
            self.override_callers.add(caller)
        elif self.overriding(now_s):
            return Decision(False, reason=OVERRIDDEN, detail="operator override active")
        v, w, clamped = plausibility.clamp_command(v_m_s, omega_rad_s, self.bounds)
        limited = False
        if drive_time_s is not None:
            previous, dt = None, 0.0
            if self.applied is not None:
                previous, dt = self.applied[:2], drive_time_s - self.applied[2]
            v, w, limited = plausibility.limit_acceleration(v, w, previous, dt, self.bounds)
            self.applied = (v, w, drive_time_s)
        if clamped:
            return Decision(True, v, w, CLAMPED, "(%.3g m/s, %.3g rad/s) clamped to (%.3g, %.3g)" % (
                v_m_s, omega_rad_s, v, w))
        if limited:
            return Decision(True, v, w, ACCEL_LIMITED, "(%.3g m/s, %.3g rad/s) ramped to (%.3g, %.3g)" % (
                v_m_s, omega_rad_s, v, w))
        return Decision(True, v, w)


def resolve_sources(names, namespace):
    """Absolute node names of ``names``: relative ones are in the robot's ``namespace`` (e.g. '/robot1/')."""
    ns = "/" + namespace.strip("/") + "/" if namespace.strip("/") else "/"
    return tuple(n if n.startswith("/") else ns + n for n in names)
