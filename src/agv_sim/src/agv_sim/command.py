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
  limits of robot.yaml (``agv_common.plausibility.clamp_command``), counted as ``clamped``.
"""
from dataclasses import dataclass
from typing import Optional

from agv_common import plausibility

from agv_sim.hardware import cmd_vel_problem

CONTROL, OVERRIDE = "cmd_vel", "cmd_vel_override"
WRONG_SOURCE, OVERRIDDEN, MALFORMED, CLAMPED = "wrong_source", "overridden", "malformed", "clamped"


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

    def overriding(self, now_s):
        return self.override_s is not None and now_s - self.override_s < self.override_hold_s

    def decide(self, topic, caller, v_m_s, omega_rad_s, now_s):
        """Decision for a command (v m/s, omega rad/s) from ``caller`` on ``topic`` (CONTROL or OVERRIDE)."""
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
        if clamped:
            return Decision(True, v, w, CLAMPED, "(%.3g m/s, %.3g rad/s) clamped to (%.3g, %.3g)" % (
                v_m_s, omega_rad_s, v, w))
        return Decision(True, v, w)


def resolve_sources(names, namespace):
    """Absolute node names of ``names``: relative ones are in the robot's ``namespace`` (e.g. '/robot1/')."""
    ns = "/" + namespace.strip("/") + "/" if namespace.strip("/") else "/"
    return tuple(n if n.startswith("/") else ns + n for n in names)
