"""The virtual leader robot (SPEC Sec. 10, paper Sec. 6.3, Eq. 53).

A list of segments run one after another from the start signal: ``line`` from a start to an end
position at constant v_d (the paper's straight path), ``arc`` from a start pose at (v_d,
omega_d) for a duration. Before the start it waits at the first segment's start pose; after the
last segment it holds the last end pose. Times in s since the start signal, lengths in m.
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

from agv_common.angles import wrap_angle


@dataclass(frozen=True)
class Reference:
    """Virtual robot pose (x_m, y_m, theta_rad) in map and its velocities (v_m_s, omega_rad_s)."""
    x_m: float
    y_m: float
    theta_rad: float
    v_m_s: float
    omega_rad_s: float

    @property
    def pose(self):
        return (self.x_m, self.y_m, self.theta_rad)


@dataclass(frozen=True)
class _Piece:
    start: Tuple[float, float, float]
    v_m_s: float
    omega_rad_s: float
    duration_s: float


def unicycle_motion(start, v_m_s, omega_rad_s, t_s):
    """Exact solution of Eq. 53 for constant (v, omega) after t_s from pose ``start``."""
    x, y, theta = start
    if abs(omega_rad_s) < 1e-12:
        return (x + v_m_s * t_s * math.cos(theta), y + v_m_s * t_s * math.sin(theta), wrap_angle(theta))
    turn = omega_rad_s * t_s
    radius = v_m_s / omega_rad_s
    return (x + radius * (math.sin(theta + turn) - math.sin(theta)),
            y - radius * (math.cos(theta + turn) - math.cos(theta)),
            wrap_angle(theta + turn))


def _piece(segment):
    """A scenario segment (agv_common.config.Segment) as a constant-velocity piece.

    A line's heading is its direction of travel (atan2 of end - start): a unicycle cannot move
    sideways, so the theta fields of a line are not used.
    """
    if segment.type == "line":
        dx = segment.end[0] - segment.start[0]
        dy = segment.end[1] - segment.start[1]
        length = math.hypot(dx, dy)
        if length <= 0.0:
            raise ValueError("a line segment needs distinct start and end positions")
        start = (segment.start[0], segment.start[1], math.atan2(dy, dx))
        return _Piece(start, segment.v_m_s, 0.0, length / segment.v_m_s)
    if segment.type == "arc":
        return _Piece(tuple(segment.start), segment.v_m_s, segment.omega_rad_s, segment.duration_s)
    raise ValueError("unknown segment type %r" % (segment.type,))


class VirtualRobot:
    """Reference trajectory of Sec. 10: ``reference(t_s)`` for t_s since the start (None = not started)."""

    def __init__(self, segments: Sequence):
        if not segments:
            raise ValueError("a virtual robot needs at least one trajectory segment")
        self._pieces = [_piece(s) for s in segments]
        last = self._pieces[-1]
        self._end_pose = unicycle_motion(last.start, last.v_m_s, last.omega_rad_s, last.duration_s)

    @property
    def duration_s(self):
        """Time from the start signal to the end of the last segment, s."""
        return sum(p.duration_s for p in self._pieces)

    @property
    def start_pose(self):
        return self._pieces[0].start

    @property
    def end_pose(self):
        return self._end_pose

    def reference(self, t_s):
        """Pose and velocities at t_s s after the start; waits before it, holds the end after it."""
        if t_s is None or t_s < 0.0:
            return Reference(*self.start_pose, 0.0, 0.0)
        for piece in self._pieces:
            if t_s < piece.duration_s:
                pose = unicycle_motion(piece.start, piece.v_m_s, piece.omega_rad_s, t_s)
                return Reference(*pose, piece.v_m_s, piece.omega_rad_s)
            t_s -= piece.duration_s
        return Reference(*self._end_pose, 0.0, 0.0)
