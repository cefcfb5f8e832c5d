"""One control step: virtual robot, APF and tracking law together (SPEC Secs. 9-10, Eqs. 50-63).

ROS-free: the node feeds the EKF pose, the time since the start signal and the obstacles.

``params.avoidance`` selects the way past the APF's local minima (issue 15, README "Avoidance"):
``paper`` is Eqs. 50-52 alone. ``vortex`` adds the rotational term of ``potential.rotational`` for
every obstacle inside R, its passing side latched when the obstacle enters R, all sides flipped
after ``stall_time_s`` held back. ``stall`` adds those terms only after ``stall_time_s`` held
back, until R is clear. ``yield`` runs the virtual robot on its own clock, slowed while the robot
is behind it and stepped back when it has ended with its robot standing off it. ``vortex_yield``
and ``stall_yield`` combine them. In every mode ``approach_limited`` (unless its rate is 0) keeps
the approach speed to each obstacle below a rate times the clearance. Each robot decides alone,
with no communication.
"""
import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from agv_apf_control.params import ControlParams
from agv_apf_control.potential import Obstacle, passing_side, total_gradient
from agv_apf_control.tracking import TrackingError, scale_velocity, tracking_error, tracking_law
from agv_apf_control.virtual_robot import Reference, VirtualRobot

#: A robot this far (m) from its virtual robot or closer is not held back (stall detection).
_HELD_BACK_M = 0.05


@dataclass(frozen=True)
class ControlOutput:
    """Everything one step computed: the command and the internals for ``control/state``."""
    reference: Reference
    error: TrackingError
    apf_gradient: Tuple[float, float]     # Eq. 56 sum (with the rotational terms in use), global frame
    v_m_s: float                          # commanded, after scaling
    omega_rad_s: float
    active_obstacles: List[int]           # robot ids, -k for static obstacle k, inside R


def approach_limited(robot_pose, v_m_s, obstacles, rate_per_s):
    """``v_m_s`` limited so that the robot approaches no obstacle faster than ``rate_per_s`` (1/s)
    times its clearance l - r: v cos(phi) <= rate (l - r), phi the angle from the heading to the
    obstacle. Beyond the paper (issue 15): while every robot keeps it, a pair's clearance can at most
    decay exponentially (rate 2 x rate_per_s), so it never reaches 0; inside r it drives the robot
    out. ``rate_per_s`` 0 (or inf) switches it off. omega is left alone (turning away stays free).
    """
    if not 0.0 < rate_per_s < math.inf:
        return v_m_s
    for o in obstacles:
        dx, dy = o.x_m - robot_pose[0], o.y_m - robot_pose[1]
        l_m = math.hypot(dx, dy)
        if l_m >= o.R_m or l_m < 1e-9:
            continue
        toward = (math.cos(robot_pose[2]) * dx + math.sin(robot_pose[2]) * dy) / l_m    # cos(phi)
        bound = rate_per_s * (l_m - o.r_m)
        if v_m_s * toward > bound:
            v_m_s = bound / toward
    return v_m_s


def yield_rate(lag_m, params):
    """Leader-aware yielding: the virtual robot's clock rate, 1 while the robot is less than
    ``yield_start_m`` behind it, falling linearly to ``yield_min_rate`` at ``yield_full_m`` and beyond.

    Never 0: the tracking law (Eq. 61) turns the robot towards a lateral error only through v_d, so
    a leader that stopped would leave a robot that was pushed aside standing there for good.
    """
    fraction = (lag_m - params.yield_start_m) / (params.yield_full_m - params.yield_start_m)
    return 1.0 - (1.0 - params.yield_min_rate) * min(1.0, max(0.0, fraction))


class Controller:
    """Virtual-leader tracking with APF collision avoidance for one robot."""

    def __init__(self, params: ControlParams, virtual_robot: VirtualRobot, fixed_obstacles: Sequence[Obstacle] = (),
                 static_keys: Iterable[int] = ()):
        """``static_keys``: robot ids the scenario declares static (``fixed_obstacles`` are static too);
        every other obstacle is a robot that may move."""
        self.params = params
        self.virtual_robot = virtual_robot
        self.fixed_obstacles = list(fixed_obstacles)
        self.static_keys = frozenset(static_keys) | {o.key for o in self.fixed_obstacles}
        self._sides: Dict[int, int] = {}      # obstacle key -> passing side, while it is inside R
        self._held_s = 0.0                    # time held back so far (stall), s
        self._escaping = False                # stall: rotational terms on
        self._last_t_s: Optional[float] = None
        self._leader_s = 0.0                  # yield: the virtual robot's own clock since the start, s
        self._last_ref_t_s: Optional[float] = None
        self._still_s = 0.0                   # yield: time the robot stood still off its ended leader, s
        self._last_v = 0.0                    # last commanded v, m/s
        self._last_push = 0.0                 # last |Eq. 56 sum|, m

    def _passing_side(self, robot_pose, obstacle):
        """Another robot that may move: always +1 (counter-clockwise), so two robots' terms are
        opposite and turn the pair about its midpoint (a roundabout; opposite senses would carry the
        pair off together). A static obstacle: the side of ``passing_side`` (the shorter way round)."""
        if obstacle.key not in self.static_keys:
            return 1
        return passing_side(robot_pose, obstacle, math.radians(self.params.prefer_right_deg))

    def _update_sides(self, robot_pose, obstacles):
        """Latch a passing side for each obstacle entering R, forget those that left it."""
        inside = set()
        for o in obstacles:
            if math.hypot(robot_pose[0] - o.x_m, robot_pose[1] - o.y_m) < o.R_m:
                inside.add(o.key)
                if o.key not in self._sides:
                    self._sides[o.key] = self._passing_side(robot_pose, o)
        for key in [k for k in self._sides if k not in inside]:
            del self._sides[key]

    def _fade(self, robot_pose, obstacles):
        """1, falling linearly to 0 as the robot comes within ``vortex_fade_m`` of r of any obstacle:
        there the field is the paper's (the rotational terms cannot push it into r)."""
        clearance_m = min((math.hypot(robot_pose[0] - o.x_m, robot_pose[1] - o.y_m) - o.r_m for o in obstacles),
                          default=math.inf)
        return min(1.0, max(0.0, clearance_m / self.params.vortex_fade_m))

    def _rotating(self):
        mode = self.params.avoidance
        return mode.startswith("vortex") or (mode.startswith("stall") and self._escaping)

    def _reference(self, robot_pose, t_s):
        """The virtual robot at ``t_s``; with yielding, at its own clock, which runs at the rate
        ``yield_rate`` of how far the robot is behind it along its heading (not aside: Eq. 61's
        lateral stiffness k2 v_d^2 needs v_d; velocities scaled alike: a consistent leader)
        and steps back (``_rewind``) when it has ended with its robot standing still off it."""
        if not self.params.avoidance.endswith("yield") or t_s is None:
            return self.virtual_robot.reference(t_s)
        dt_s = 0.0 if self._last_ref_t_s is None else max(0.0, t_s - self._last_ref_t_s)
        self._last_ref_t_s = t_s
        here = self.virtual_robot.reference(self._leader_s)
        aside_m = abs(math.cos(here.theta_rad) * (here.y_m - robot_pose[1])
                      - math.sin(here.theta_rad) * (here.x_m - robot_pose[0]))
        ended = self._leader_s >= self.virtual_robot.duration_s
        still = (ended and aside_m > max(_HELD_BACK_M, 2.0 * self._last_push)
                 and abs(self._last_v) < self.params.stall_speed_m_s)
        self._still_s = self._still_s + dt_s if still else 0.0
        if self._still_s >= self.params.stall_time_s:
            self._rewind(robot_pose)
        behind_m = (math.cos(here.theta_rad) * (here.x_m - robot_pose[0])
                    + math.sin(here.theta_rad) * (here.y_m - robot_pose[1]))
        rate = yield_rate(behind_m, self.params)
        self._leader_s += rate * dt_s
        r = self.virtual_robot.reference(self._leader_s)
        return Reference(r.x_m, r.y_m, r.theta_rad, rate * r.v_m_s, rate * r.omega_rad_s)

    def _rewind(self, robot_pose, sample_s=0.25):
        """Set the leader's clock ``rewind_s`` before its path point closest to the robot: Eq. 61
        corrects a lateral error only while v_d != 0, so a robot pushed aside after its leader
        stopped gets a moving leader again (beyond the paper)."""
        times = [k * sample_s for k in range(int(self.virtual_robot.duration_s / sample_s) + 1)]
        closest = min(times, key=lambda t: math.hypot(*(a - b for a, b in zip(
            self.virtual_robot.reference(t).pose[:2], robot_pose[:2]))))
        self._leader_s = max(0.0, closest - self.params.rewind_s)
        self._still_s = 0.0

    def _update_stall(self, t_s, v_m_s, held_back):
        """After ``stall_time_s`` held back with obstacles inside R: ``stall`` starts escaping (the
        rotational terms on until R is clear), ``vortex*`` flips every passing side (the chosen
        sense met a second obstacle: try the other way round)."""
        dt_s = 0.0 if self._last_t_s is None else max(0.0, t_s - self._last_t_s)
        self._last_t_s = t_s
        if not self._sides:
            self._escaping, self._held_s = False, 0.0
            return
        self._held_s = self._held_s + dt_s if held_back and abs(v_m_s) < self.params.stall_speed_m_s else 0.0
        if self._held_s < self.params.stall_time_s:
            return
        if self.params.avoidance.startswith("vortex"):
            self._sides = {key: -side for key, side in self._sides.items()}
            self._held_s = 0.0
        self._escaping = True

    def step(self, robot_pose, t_s: Optional[float], moving_obstacles: Sequence[Obstacle] = ()) -> ControlOutput:
        """Command for ``robot_pose`` (x_m, y_m, theta_rad, map) at ``t_s`` s after the start.

        ``t_s`` None means the start signal has not come: the virtual robot waits at its start pose
        and the command is zero (the robot holds still).
        """
        p = self.params
        reference = self._reference(robot_pose, t_s)
        obstacles = list(self.fixed_obstacles) + list(moving_obstacles)
        self._update_sides(robot_pose, obstacles)
        lag_m = math.hypot(reference.x_m - robot_pose[0], reference.y_m - robot_pose[1])
        sides = self._sides if self._rotating() and lag_m > _HELD_BACK_M else None
        gx, gy, active = total_gradient(robot_pose[:2], obstacles, p.max_slope_per_m, p.apf_gain,
                                        sides, p.vortex_ratio * self._fade(robot_pose, obstacles))
        self._last_push = math.hypot(gx, gy)
        error = tracking_error(reference.pose, robot_pose, (gx, gy), p.max_position_error_m)
        if t_s is None:
            return ControlOutput(reference, error, (gx, gy), 0.0, 0.0, active)
        v, omega = tracking_law(error, reference.v_m_s, reference.omega_rad_s, p.k1, p.k2, p.k3)
        v, omega = scale_velocity(v, omega, p.max_v_m_s, p.max_omega_rad_s, p.max_wheel_speed_m_s,
                                  p.wheel_separation_m)
        v = approach_limited(robot_pose, v, obstacles, p.approach_rate_per_s)
        self._last_v = v
        if p.avoidance != "paper" and p.avoidance != "yield":
            self._update_stall(t_s, v, lag_m > _HELD_BACK_M)
        return ControlOutput(reference, error, (gx, gy), v, omega, active)
