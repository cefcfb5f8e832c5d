"""The lab: robot states shared between the simulator's nodes, contacts, and lock-step time (no ROS).

Time (``use_sim_time`` true): the world node owns ``/clock``. It publishes t_k, waits until every
present hardware node has reported its true state at t_k (each integrates its own physics in
fixed steps up to t_k, rendering a camera frame first when one is due), publishes the gathered
world state and the OptiTrack poses at t_k, then advances to t_(k+1) = t_k + clock_step_s, no
earlier than t_(k+1) / real_time_factor wall seconds after the start. A slow machine therefore
slows simulated time; no physics step is ever skipped. A hardware node that stays silent for
``step_timeout_s`` wall seconds is marked absent (logged, counted) and no longer waited for until
it reports again. Wall-clock mode (``use_sim_time`` false): nobody waits; every hardware node
integrates to its own clock and keeps running when the world is unreachable.
"""
import math
from dataclasses import dataclass

from agv_sim.drive import unicycle_step

FIELDS = ("robot_id", "stamp_s", "x", "y", "theta", "v", "omega", "theta_p", "omega_p", "push_x", "push_y")
N_FIELDS = len(FIELDS)


@dataclass
class RobotState:
    """True state of one robot at ``stamp_s``: pose (m, m, rad), body twist (m/s, rad/s),
    platform angle and rate (rad, rad/s) and the contact push the world applied (m)."""
    robot_id: int
    stamp_s: float
    x: float
    y: float
    theta: float
    v: float = 0.0
    omega: float = 0.0
    theta_p: float = 0.0
    omega_p: float = 0.0
    push_x: float = 0.0
    push_y: float = 0.0

    def row(self):
        return [float(getattr(self, name)) for name in FIELDS]

    @property
    def pose(self):
        return (self.x, self.y, self.theta)


def state_from_row(row):
    """A RobotState from one row of FIELDS; ValueError on a wrong length or a non-finite value."""
    if len(row) != N_FIELDS:
        raise ValueError("a robot state has %d fields, got %d" % (N_FIELDS, len(row)))
    values = [float(v) for v in row]
    if not all(math.isfinite(v) for v in values):
        raise ValueError("a robot state holds a non-finite value")
    if values[0] < 1 or values[0] != int(values[0]):
        raise ValueError("robot_id must be a positive integer, got %r" % values[0])
    return RobotState(int(values[0]), *values[1:])


def encode_states(states):
    """Flat list of rows (the data of a std_msgs/Float64MultiArray with dims [robots, FIELDS])."""
    return [v for s in states for v in s.row()]


def decode_states(data):
    if len(data) % N_FIELDS:
        raise ValueError("state array length %d is not a multiple of %d" % (len(data), N_FIELDS))
    return [state_from_row(data[i:i + N_FIELDS]) for i in range(0, len(data), N_FIELDS)]


def extrapolate(state, t_s, max_s):
    """(pose2d, theta_p) of a robot at t_s from its last state, moving on as a unicycle for at most
    ``max_s`` (then held): how the other robots are rendered at an image's own stamp."""
    dt = min(max(t_s - state.stamp_s, 0.0), max_s)
    return unicycle_step(state.pose, state.v, state.omega, dt), state.theta_p + state.omega_p * dt


class Contacts:
    """Robot-robot (body radii) and robot-wall (arena) contacts: detection, counting, separation."""

    def __init__(self, arena, radius_by_id, margin_m=0.0, release_m=0.01):
        self.arena, self.radius = arena, dict(radius_by_id)
        self.margin_m, self.release_m = margin_m, release_m
        self.active = set()
        self.count = 0

    def _pairs(self, states):
        for i, a in enumerate(states):
            for b in states[i + 1:]:
                yield a, b, math.hypot(b.x - a.x, b.y - a.y), self.radius[a.robot_id] + self.radius[b.robot_id]

    def _walls(self, s):
        r, ar = self.radius[s.robot_id], self.arena
        return {"x_min": s.x - r - ar.x_min, "x_max": ar.x_max - s.x - r,
                "y_min": s.y - r - ar.y_min, "y_max": ar.y_max - s.y - r}

    def update(self, states, t_s):
        """Returns (pushes {robot_id: (dx, dy)} that end every penetration, new contact events
        [(t_s, robot_id, other)] with other a robot id or a wall name)."""
        pushes = {s.robot_id: [0.0, 0.0] for s in states}
        events, touching = [], set()
        for a, b, dist, reach in self._pairs(states):
            key = (a.robot_id, b.robot_id)
            self._track(key, dist - reach, touching, events, t_s)
            if dist < reach:
                ux, uy = ((b.x - a.x) / dist, (b.y - a.y) / dist) if dist > 1e-9 else (1.0, 0.0)
                depth = (reach - dist) / 2.0
                pushes[a.robot_id][0] -= ux * depth
                pushes[a.robot_id][1] -= uy * depth
                pushes[b.robot_id][0] += ux * depth
                pushes[b.robot_id][1] += uy * depth
        for s in states:
            for wall, gap in self._walls(s).items():
                self._track((s.robot_id, wall), gap, touching, events, t_s)
                if gap < 0.0:
                    axis = 0 if wall.startswith("x") else 1
                    pushes[s.robot_id][axis] += -gap if wall.endswith("min") else gap
        self.active = {k for k in self.active if k in touching}
        return {k: tuple(v) for k, v in pushes.items()}, events

    def _track(self, key, gap_m, touching, events, t_s):
        if gap_m < self.margin_m:
            touching.add(key)
            if key not in self.active:
                self.active.add(key)
                self.count += 1
                events.append((t_s, key[0], key[1]))
        elif key in self.active and gap_m < self.margin_m + self.release_m:
            touching.add(key)       # hysteresis: a contact ends only once clearly apart


class Lockstep:
    """Who has reported at the current clock step, and when the world may advance (see above)."""

    def __init__(self, robot_ids, step_s, step_timeout_s):
        self.step_s, self.timeout_s = step_s, step_timeout_s
        self.k = 0
        self.last_stamp = {rid: -math.inf for rid in robot_ids}
        self.last_wall = {rid: None for rid in robot_ids}
        self.absent = set()
        self.absent_events = 0

    @property
    def t_s(self):
        return self.k * self.step_s

    def report(self, robot_id, stamp_s, wall_s):
        if robot_id not in self.last_stamp:
            return False
        self.last_stamp[robot_id] = max(self.last_stamp[robot_id], stamp_s)
        self.last_wall[robot_id] = wall_s
        self.absent.discard(robot_id)
        return True

    def waiting_for(self):
        t = self.t_s - 1e-9
        return sorted(r for r, s in self.last_stamp.items() if s < t and r not in self.absent)

    def expire(self, wall_s, since_wall_s):
        """Mark robots silent for step_timeout_s (since their last report, or ``since_wall_s``)."""
        newly = []
        for rid in self.waiting_for():
            last = self.last_wall[rid] if self.last_wall[rid] is not None else since_wall_s
            if wall_s - max(last, since_wall_s) > self.timeout_s:
                self.absent.add(rid)
                self.absent_events += 1
                newly.append(rid)
        return newly

    def ready(self):
        return not self.waiting_for()

    def advance(self):
        self.k += 1
        return self.t_s


def pacing_delay_s(t_s, rtf, wall_start_s, wall_now_s):
    """Wall seconds to sleep before publishing sim time t_s at real-time factor rtf (<= 0: none)."""
    if rtf <= 0.0:
        return 0.0
    return max(0.0, wall_start_s + t_s / rtf - wall_now_s)
