"""One control step: virtual robot, APF and tracking law together (SPEC Secs. 9-10, Eqs. 50-63).

ROS-free: the node feeds the EKF pose, the time since the start signal and the obstacles.

``params.avoidance`` selects the way past the APF's local minima (issue 15, README "Avoidance"):
``paper`` is Eqs. 50-52 alone. ``vortex`` adds the rotational term of ``potential.rotational`` for
every obstacle inside R: about a static obstacle on the shorter side towards the robot's leader
unless a wall closes it, flipped after ``stall_time_s`` held back; about another robot in the
pair's common sense (``_pair_sense``). ``stall`` adds those terms only after ``stall_time_s`` held
back, until R is clear. ``yield`` runs the virtual robot on its own clock, slowed while the robot
is behind it. ``vortex_yield`` and ``stall_yield`` combine them. Every mode but ``paper`` also:
keeps the APF from pushing the robot into a wall of the arena; gives Eq. 61's lateral term at
least ``lateral_speed_floor_m_s``; once the leader has ended, releases the APF near the goal and
reaches the end pose with ``tracking.posture_law``; steers with the field about an uncertain
robot's nominal r (``Obstacle.for_field``) and bounds the approach by its grown r; keeps a robot
forgotten inside R in the approach limit (``_update_vanished``); ``*_yield`` lets a leader that
yielded catch up (``yield_rate``). In every mode ``approach_limited`` (unless its rate is 0) keeps
the approach speed to each obstacle and wall below a rate times the clearance. Each robot decides
alone, with no communication.
"""
import math
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from agv_apf_control.params import ControlParams
from agv_apf_control.potential import Obstacle, passing_side, total_gradient
from agv_apf_control.tracking import TrackingError, posture_law, scale_velocity, sinc, tracking_error, tracking_law
from agv_apf_control.virtual_robot import Reference, VirtualRobot
from agv_common.angles import wrap_angle

#: A robot this far (m) from its virtual robot or closer is not held back (stall detection).
_HELD_BACK_M = 0.05
#: The approach limit keeps the clearance above this (m), not above 0: one control step moves the robot
#: on an arc, the limit bounds the speed along the heading (a pair held at exactly r ended 1e-15 m inside).
_LIMIT_MARGIN_M = 1e-3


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
    out. r is the obstacle's grown r (``Obstacle.margin_m``: where an unseen robot may be); inside
    that margin but outside the nominal r the robot only may not approach (v cos(phi) <= 0): it is
    not driven out of a region that grows while the other robot is unseen (a robot that stopped at
    its goal, unseen 1.5 s, had grown past another robot 0.9 m away, which fled at full speed).
    ``rate_per_s`` 0 (or inf) switches it off. omega is left alone (turning away stays free).
    """
    if not 0.0 < rate_per_s < math.inf:
        return v_m_s
    for o in obstacles:
        dx, dy = o.x_m - robot_pose[0], o.y_m - robot_pose[1]
        l_m = math.hypot(dx, dy)
        if l_m >= o.R_m or l_m < 1e-9:
            continue
        toward = (math.cos(robot_pose[2]) * dx + math.sin(robot_pose[2]) * dy) / l_m    # cos(phi)
        bound = rate_per_s * (l_m - o.r_m - _LIMIT_MARGIN_M)
        if bound < 0.0 and o.margin_m > 0.0:
            bound = min(0.0, rate_per_s * (l_m - (o.r_m - o.margin_m) - _LIMIT_MARGIN_M))
        if v_m_s * toward > bound:
            v_m_s = bound / toward
    return v_m_s


def yield_rate(lag_m, params, late=False):
    """Leader-aware yielding: the virtual robot's clock rate, 1 while the robot is less than
    ``yield_start_m`` behind it, falling linearly to ``yield_min_rate`` at ``yield_full_m`` and beyond.

    Never 0: the tracking law (Eq. 61) turns the robot towards a lateral error only through v_d, so
    a leader that stopped would leave a robot that was pushed aside standing there for good.

    ``late``: the clock is behind the common clock (the leader yielded). Then, once the conflict is
    over (the robot less than ``yield_start_m`` behind), the clock catches up: the rate rises
    linearly from 1 at ``yield_start_m`` behind to ``yield_max_rate`` with the robot on the leader
    or ahead of it. Without it a leader that waited 5 s ended 5 s late, the robot still on its way
    when the scenario was over (or, pushed ahead of it by the field, waiting for it).
    """
    fraction = (lag_m - params.yield_start_m) / (params.yield_full_m - params.yield_start_m)
    if fraction >= 0.0 or not late:
        return 1.0 - (1.0 - params.yield_min_rate) * min(1.0, max(0.0, fraction))
    return 1.0 + (params.yield_max_rate - 1.0) * min(1.0, (params.yield_start_m - lag_m) / params.yield_start_m)


class Controller:
    """Virtual-leader tracking with APF collision avoidance for one robot."""

    def __init__(self, params: ControlParams, virtual_robot: VirtualRobot, fixed_obstacles: Sequence[Obstacle] = (),
                 static_keys: Iterable[int] = (), arena=None):
        """``static_keys``: robot ids the scenario declares static (``fixed_obstacles`` are static too);
        every other obstacle is a robot that may move. ``arena`` (agv_common.config.Arena, the map's
        walls) or None: no walls."""
        self.arena = arena
        self.params = params
        self.virtual_robot = virtual_robot
        self.fixed_obstacles = list(fixed_obstacles)
        self.static_keys = frozenset(static_keys) | {o.key for o in self.fixed_obstacles}
        self._sides: Dict[int, int] = {}      # obstacle key -> passing side, while it is inside R
        self._anchor = None                   # stall: (x_m, y_m, t_s) where the robot was held back from
        self._escaping = False                # stall: rotational terms on
        self._leader_s = 0.0                  # yield: the virtual robot's own clock since the start, s
        self._last_ref_t_s: Optional[float] = None
        self._ended = False                   # the virtual robot holds its end pose
        self._holding = False                 # terminal: within posture_hold_m, Eqs. 60-61 hold the pose
        self._reverse: Optional[bool] = None  # terminal: posture law driven backwards (goal was behind)
        self._last_v = 0.0                    # last commanded v, m/s
        self._last_reference: Optional[Reference] = None
        self._inside: Dict[int, Obstacle] = {}    # moving robots inside their (grown) R at the last step
        self._vanished: Dict[int, Tuple[Obstacle, float]] = {}   # ... no longer reported: (last obstacle, since)

    def _passing_side(self, robot_pose, obstacle):
        """Another robot that may move: ``_pair_sense``, the same for both robots, so the two terms are
        opposite and turn the pair about its midpoint (a roundabout; opposite senses would carry the
        pair off together). A static obstacle: the side of ``passing_side`` (the shorter way round),
        unless a wall blocks that side and not the other (``_wall_blocks``)."""
        if obstacle.key not in self.static_keys:
            return self._pair_sense(robot_pose, obstacle)
        side = passing_side(self._intent_pose(robot_pose), obstacle, math.radians(self.params.prefer_right_deg))
        if self._wall_blocks(robot_pose, obstacle, side) and not self._wall_blocks(robot_pose, obstacle, -side):
            return -side
        return side

    def _intent_pose(self, robot_pose):
        """The robot's position with the heading it means to drive: towards its leader when more than
        ``yield_start_m`` from it, else the leader's heading (not the momentary heading, which is the
        last detour's)."""
        x, y = robot_pose[0], robot_pose[1]
        ref = self._last_reference
        if ref is None:
            return robot_pose
        if math.hypot(ref.x_m - x, ref.y_m - y) > self.params.yield_start_m:
            return (x, y, math.atan2(ref.y_m - y, ref.x_m - x))
        return (x, y, ref.theta_rad)

    def _pair_sense(self, robot_pose, obstacle, current=1):
        """The rotation sense of a pair of robots, the same for both: the sign of the angular momentum
        of their relative motion, d x (v_other - v_own) (d from this robot to the other; the other
        robot computes (-d) x (-(v_other - v_own)), the same number), so the pair turns the way it is
        already turning and neither has to cross the other's path. Re-evaluated every step with a
        hysteresis: the sense changes only when the relative motion misses by more than
        ``roundabout_bias_m`` on the other side (counter-clockwise first, the default of head-on and
        symmetric encounters), and stays while the relative speed is below ``stall_speed_m_s``
        (the direction is then unknown). Own velocity: the last command along the heading; the
        other's: its estimate (the tracker's)."""
        wx = obstacle.vx_m_s - self._last_v * math.cos(robot_pose[2])
        wy = obstacle.vy_m_s - self._last_v * math.sin(robot_pose[2])
        w = math.hypot(wx, wy)
        if w < self.params.stall_speed_m_s:
            return current
        miss_m = ((obstacle.x_m - robot_pose[0]) * wy - (obstacle.y_m - robot_pose[1]) * wx) / w
        if miss_m < -self.params.roundabout_bias_m:
            return -1
        if miss_m > self.params.roundabout_bias_m:
            return 1
        return current

    def _wall_blocks(self, robot_pose, obstacle, side):
        """Whether passing ``obstacle`` on ``side`` (+1: on the robot's right) leads through a gap to a
        wall too narrow for the robot: the point ``r_m + vortex_fade_m`` beside the obstacle, across
        the line from the robot, lies closer than ``wall_clearance_m`` to a wall (or outside)."""
        a = self.arena
        if a is None or self.params.avoidance == "paper":
            return False
        dx, dy = obstacle.x_m - robot_pose[0], obstacle.y_m - robot_pose[1]
        l_m = math.hypot(dx, dy)
        if l_m < 1e-9:
            return False
        reach = obstacle.r_m + self.params.vortex_fade_m
        x, y = obstacle.x_m + side * reach * dy / l_m, obstacle.y_m - side * reach * dx / l_m
        return min(x - a.x_min, a.x_max - x, y - a.y_min, a.y_max - y) < self.params.wall_clearance_m

    def _update_sides(self, robot_pose, obstacles):
        """Latch a passing side for each obstacle entering R, forget those that left it."""
        inside = set()
        for o in obstacles:
            if math.hypot(robot_pose[0] - o.x_m, robot_pose[1] - o.y_m) < o.R_m:
                inside.add(o.key)
                if o.key not in self._sides:
                    self._sides[o.key] = self._passing_side(robot_pose, o)
                elif o.key not in self.static_keys:
                    self._sides[o.key] = self._pair_sense(robot_pose, o, self._sides[o.key])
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
        lateral stiffness k2 v_d^2 needs v_d; velocities scaled alike: a consistent leader).
        Also notes whether the leader has ended (``self._ended``)."""
        if not self.params.avoidance.endswith("yield") or t_s is None:
            self._ended = t_s is not None and t_s >= self.virtual_robot.duration_s
            return self.virtual_robot.reference(t_s)
        if self._last_ref_t_s is None:
            # the first step after the start signal (or a node started late, e.g. respawned): the
            # leader has run on the common clock so far, not from its start pose
            self._leader_s = t_s
        dt_s = 0.0 if self._last_ref_t_s is None else max(0.0, t_s - self._last_ref_t_s)
        self._last_ref_t_s = t_s
        here = self.virtual_robot.reference(self._leader_s)
        behind_m = (math.cos(here.theta_rad) * (here.x_m - robot_pose[0])
                    + math.sin(here.theta_rad) * (here.y_m - robot_pose[1]))
        rate = yield_rate(behind_m, self.params, self._leader_s < t_s)
        if rate > 1.0:
            # catching up: never past the common clock, never faster than the robot may drive
            rate = min(rate, max(1.0, (t_s - self._leader_s) / dt_s) if dt_s > 0.0 else 1.0,
                       max(1.0, self.params.max_v_m_s / max(abs(here.v_m_s), 1e-9)))
        self._leader_s += rate * dt_s
        self._ended = self._leader_s >= self.virtual_robot.duration_s
        r = self.virtual_robot.reference(self._leader_s)
        return Reference(r.x_m, r.y_m, r.theta_rad, rate * r.v_m_s, rate * r.omega_rad_s)

    def _wall_obstacles(self, robot_pose):
        """The closest point of each arena wall as an obstacle of the approach limit (r =
        ``wall_clearance_m``, R = ``wall_range_m``); none without an arena. Key -1001 .. -1004."""
        a = self.arena
        if a is None:
            return []
        x, y = robot_pose[0], robot_pose[1]
        p = self.params
        points = ((a.x_min, y), (a.x_max, y), (x, a.y_min), (x, a.y_max))
        return [Obstacle(-1001 - k, px, py, p.wall_clearance_m, p.wall_range_m) for k, (px, py) in enumerate(points)]

    def _off_walls(self, robot_pose, push_x, push_y, walls):
        """The APF push (-Eq. 56 sum) without its component into a wall closer than its range:
        removed in proportion, fully at the wall's clearance (the rotational terms have no idea
        where the walls are; they must not carry the robot into one)."""
        for w in walls:
            nx, ny = w.x_m - robot_pose[0], w.y_m - robot_pose[1]
            l_m = math.hypot(nx, ny)
            if l_m >= w.R_m or l_m < 1e-9:
                continue
            into = (push_x * nx + push_y * ny) / l_m
            if into <= 0.0:
                continue
            weight = min(1.0, (w.R_m - l_m) / (w.R_m - w.r_m))
            push_x -= weight * into * nx / l_m
            push_y -= weight * into * ny / l_m
        return push_x, push_y

    def _update_stall(self, t_s, robot_pose, held_back):
        """After ``stall_time_s`` held back with obstacles inside R: ``stall`` starts escaping (the
        rotational terms on until R is clear), ``vortex*`` flips every passing side (the chosen
        sense met a second obstacle or a wall: try the other way round). Held back: more than 5 cm
        from the leader and no farther than ``stall_speed_m_s`` x ``stall_time_s`` from where the
        robot was ``stall_time_s`` ago (a robot wriggling on the spot is held back too)."""
        p = self.params
        if not self._sides or not held_back:
            self._anchor = None
            if not self._sides:
                self._escaping = False
            return
        if self._anchor is None or math.hypot(robot_pose[0] - self._anchor[0], robot_pose[1] - self._anchor[1]) \
                > p.stall_speed_m_s * p.stall_time_s:
            self._anchor = (robot_pose[0], robot_pose[1], t_s)
            return
        if t_s - self._anchor[2] < p.stall_time_s:
            return
        if p.avoidance.startswith("vortex"):     # a pair's common sense is _pair_sense's, not flipped
            self._sides = {key: -side if key in self.static_keys else side for key, side in self._sides.items()}
        self._anchor = (robot_pose[0], robot_pose[1], t_s)
        self._escaping = True

    def step(self, robot_pose, t_s: Optional[float], moving_obstacles: Sequence[Obstacle] = ()) -> ControlOutput:
        """Command for ``robot_pose`` (x_m, y_m, theta_rad, map) at ``t_s`` s after the start.

        ``t_s`` None means the start signal has not come: the virtual robot waits at its start pose
        and the command is zero (the robot holds still).
        """
        p = self.params
        reference = self._reference(robot_pose, t_s)
        self._last_reference = reference
        obstacles = list(self.fixed_obstacles) + list(moving_obstacles)
        beyond = p.avoidance != "paper"
        # beyond the paper the field's r is the nominal one (Obstacle.for_field; R keeps the margin):
        # the uncertainty margin of r bounds the approach (approach_limited) instead of pushing the
        # robot away: inside a grown r the saturated push, larger than any tracking error, drove a
        # robot off its goal at full speed from a robot that had stopped (whole stack, crossing_45_static)
        field = [o.for_field() for o in obstacles] if beyond else obstacles
        vanished = self._update_vanished(robot_pose, t_s, moving_obstacles) if beyond else []
        self._update_sides(robot_pose, field)
        lag_m = math.hypot(reference.x_m - robot_pose[0], reference.y_m - robot_pose[1])
        sides = self._sides if self._rotating() and lag_m > _HELD_BACK_M else None
        gx, gy, active = total_gradient(robot_pose[:2], field, p.max_slope_per_m, p.apf_gain,
                                        sides, p.vortex_ratio * self._fade(robot_pose, field))
        walls = self._wall_obstacles(robot_pose) if beyond else []
        if walls:
            push_x, push_y = self._off_walls(robot_pose, -gx, -gy, walls)
            gx, gy = -push_x, -push_y
        terminal = beyond and self._ended
        if terminal:
            # the goal is clear of every obstacle; its repulsion fades within goal_release_m of it
            # (Ge & Cui 2000, with their n = 2: the repulsion x (distance to goal)^2, so near the goal
            # the pull wins by more and more; with n = 1 a push g left k1 (1 - g / goal_release_m) of
            # the pull at any distance), else the field's equilibrium sits beside the goal; the
            # approach limit below still keeps the robot outside r
            release = min(1.0, lag_m / p.goal_release_m) ** 2
            gx, gy = release * gx, release * gy
        error = tracking_error(reference.pose, robot_pose, (gx, gy), p.max_position_error_m)
        if t_s is None:
            return ControlOutput(reference, error, (gx, gy), 0.0, 0.0, active)
        if terminal:
            v, omega = self._terminal_command(reference, robot_pose, error)
        else:
            self._holding, self._reverse = False, None
            v, omega = tracking_law(error, reference.v_m_s, reference.omega_rad_s, p.k1, p.k2, p.k3)
            if beyond and abs(reference.v_m_s) < p.lateral_speed_floor_m_s:
                # Eq. 61 turns towards a lateral error only with v_d; a slowed (yielding) leader leaves a
                # robot the field pushes sideways unable to turn: the lateral term as at the floor speed
                extra = (p.lateral_speed_floor_m_s - abs(reference.v_m_s)) * (1.0 if reference.v_m_s >= 0.0 else -1.0)
                omega += p.k2 * extra * sinc(error.e_theta_rad) * error.e_y_m
        v, omega = scale_velocity(v, omega, p.max_v_m_s, p.max_omega_rad_s, p.max_wheel_speed_m_s,
                                  p.wheel_separation_m)
        v = approach_limited(robot_pose, v, obstacles + walls + vanished, p.approach_rate_per_s)
        # inside r (bound < 0) at a grazing angle the limit asks for a large reverse speed: limits again
        v, omega = scale_velocity(v, omega, p.max_v_m_s, p.max_omega_rad_s, p.max_wheel_speed_m_s,
                                  p.wheel_separation_m)
        self._last_v = v
        if beyond and p.avoidance != "yield":
            self._update_stall(t_s, robot_pose, lag_m > _HELD_BACK_M)
        return ControlOutput(reference, error, (gx, gy), v, omega, active)

    def _update_vanished(self, robot_pose, t_s, moving_obstacles):
        """Robots that were inside their R and are no longer reported (the tracker forgot a robot
        unseen for ``obstacle_memory_s``): their last obstacle (predicted position, grown r and R)
        still bounds the approach limit for another ``obstacle_memory_s``, or until the robot is
        outside its R or it is reported again; not the field. (Whole stack, crossing_45_static: robot
        2, held 0.55 m from robot 1 it had not seen for 6 s, forgot it and was pushed by a static
        robot straight back into it, 0.438 m.) Returns the ones still in force."""
        t = 0.0 if t_s is None else t_s
        now = {o.key: o for o in moving_obstacles if o.key not in self.static_keys}
        for key, o in self._inside.items():
            if key not in now:
                self._vanished[key] = (o, t)
        kept = []
        for key, (o, since) in list(self._vanished.items()):
            if key in now or t - since > self.params.obstacle_memory_s or \
                    math.hypot(robot_pose[0] - o.x_m, robot_pose[1] - o.y_m) >= o.R_m:
                del self._vanished[key]
            else:
                kept.append(o)
        self._inside = {key: o for key, o in now.items()
                        if math.hypot(robot_pose[0] - o.x_m, robot_pose[1] - o.y_m) < o.R_m}
        return kept

    def _terminal_command(self, reference, robot_pose, error):
        """The ended leader's pose with ``posture_law`` (Eq. 56's P as the goal vector): it corrects
        a lateral error, which Eqs. 60-61 with v_d = 0 cannot. Within ``posture_hold_m`` of the goal
        (left again beyond twice that) Eqs. 60-61 hold the pose (the law's angles are undefined at 0)."""
        p = self.params
        c, s = math.cos(robot_pose[2]), math.sin(robot_pose[2])
        px, py = c * error.e_x_m - s * error.e_y_m, s * error.e_x_m + c * error.e_y_m   # P back in map
        e = math.hypot(px, py)
        if e < p.posture_hold_m:
            self._holding = True
        elif e > 2.0 * p.posture_hold_m:
            self._holding = False
        if self._holding:
            self._reverse = None
            return tracking_law(error, 0.0, 0.0, p.k1, p.k2, p.k3)
        if self._reverse is None:      # latched until the hold: a goal behind the robot is backed into
            self._reverse = abs(wrap_angle(math.atan2(py, px) - robot_pose[2])) > math.pi / 2
        if not self._reverse:
            return posture_law(px, py, robot_pose[2], reference.theta_rad, p.posture_gamma, p.posture_k_alpha,
                               p.posture_h)
        # the same law for the robot turned round (heading + pi), arriving with its back to the goal
        # heading's direction of travel reversed: the real heading still ends on the goal heading
        v, omega = posture_law(px, py, robot_pose[2] + math.pi, reference.theta_rad + math.pi, p.posture_gamma,
                               p.posture_k_alpha, p.posture_h)
        return -v, omega
