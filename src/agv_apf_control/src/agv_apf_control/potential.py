"""Artificial potential field of Kowalczyk et al. 2012 (SPEC Sec. 9, paper Sec. 6.2, Eqs. 50-52, 56).

Distances in m. ``r_m`` is the radius at which the potential becomes infinite (collision
boundary of the centres), ``R_m`` the radius of the activation region (potential zero beyond).

Beyond the paper (issue 15, README "Avoidance"): a rotational (vortex) term per obstacle, its
gradient turned by 90 deg towards a passing side, gets robots out of the field's local minima.
It is perpendicular to the line from the robot to that obstacle, so it leaves the radial part of
Eqs. 50-52 (the part that keeps the robot outside r) exactly as it is.
"""
import math
from dataclasses import dataclass
from typing import Iterable, List, Mapping, Tuple

from agv_common.angles import angle_diff

#: Below this centre distance (m) the repulsion direction is undefined; +x of map is used.
_COINCIDENT_M = 1e-9


@dataclass(frozen=True)
class Obstacle:
    """A robot (``key`` = its id > 0) or static obstacle (``key`` = -k) at (x_m, y_m) in map, with
    its estimated velocity (m/s, map; 0 when unknown or static). ``margin_m`` (>= 0): how much of
    ``r_m`` and ``R_m`` is growth by the position's uncertainty (a tracked or stale robot), 0 for a
    robot seen now or a static one; ``for_field`` is the obstacle the field steers about."""
    key: int
    x_m: float
    y_m: float
    r_m: float
    R_m: float
    vx_m_s: float = 0.0
    vy_m_s: float = 0.0
    margin_m: float = 0.0

    def for_field(self):
        """The obstacle of the field (beyond the paper): r of Eq. 50 without the uncertainty margin (the
        saturated push, larger than any tracking error by design, only near the bodies), R with it (an
        uncertain robot is steered round from farther out). The grown r bounds the approach limit."""
        if self.margin_m <= 0.0:
            return self
        return Obstacle(self.key, self.x_m, self.y_m, self.r_m - self.margin_m, self.R_m, self.vx_m_s, self.vy_m_s)


def bump(l_m, r_m, R_m):
    """Eq. 50: B(l) = 0 for l < r; exp((l - r)/(l - R)) for r <= l < R; 0 for l >= R.

    Runs smoothly from 1 at l = r down to 0 at l = R.
    """
    if l_m < r_m or l_m >= R_m:
        return 0.0
    return math.exp((l_m - r_m) / (l_m - R_m))


def potential(l_m, r_m, R_m):
    """Eq. 52: V = B / (1 - B), rising from 0 at l = R to infinity at l = r (math.inf there).

    Inside r (collision) Eq. 50 gives B = 0 and so V = 0; the controller never uses V itself,
    only the saturated gradient of ``potential_slope_saturated``.
    """
    b = bump(l_m, r_m, R_m)
    if b >= 1.0:
        return math.inf
    return b / (1.0 - b)


def potential_slope(l_m, r_m, R_m):
    """Analytic dV/dl = B (r - R) / ((l - R)^2 (1 - B)^2) (SPEC Sec. 9), 1/m, unsaturated.

    Zero outside [r, R); -inf at l = r exactly.
    """
    b = bump(l_m, r_m, R_m)
    if b == 0.0:
        return 0.0
    if b >= 1.0:
        return -math.inf
    return b * (r_m - R_m) / ((l_m - R_m) ** 2 * (1.0 - b) ** 2)


def potential_slope_saturated(l_m, r_m, R_m, max_slope_per_m, gain=1.0):
    """gain * dV/dl limited to magnitude ``max_slope_per_m`` (SPEC Sec. 9: "saturate near l = r").

    ``gain`` (dimensionless, > 0) scales the potential, gain * V: 1 is Eq. 52 as written; the
    paper's scale did not survive, so it is a parameter. For l <= r (in collision, where Eq. 50
    formally switches the potential off) the slope stays at the cap, so the robot is pushed out
    at full strength instead of released.
    """
    if l_m >= R_m:
        return 0.0
    if l_m <= r_m:
        return -max_slope_per_m
    return max(gain * potential_slope(l_m, r_m, R_m), -max_slope_per_m)


def gradient(robot_xy_m, obstacle, max_slope_per_m, gain=1.0):
    """dV/dx_r, dV/dy_r of one obstacle: dV/dl (x_r - x_j)/l, (y_r - y_j)/l (SPEC Sec. 9), for gain * V.

    Returns (gx, gy), dimensionless (m of equivalent position error per m, Eq. 56). The vector
    points from the robot towards the obstacle; Eq. 56 subtracts it, pushing the robot away.
    """
    dx = robot_xy_m[0] - obstacle.x_m
    dy = robot_xy_m[1] - obstacle.y_m
    l_m = math.hypot(dx, dy)
    slope = potential_slope_saturated(l_m, obstacle.r_m, obstacle.R_m, max_slope_per_m, gain)
    if slope == 0.0:
        return 0.0, 0.0
    if l_m < _COINCIDENT_M:
        return slope, 0.0
    return slope * dx / l_m, slope * dy / l_m


def rotational(gx, gy, side, ratio):
    """Vortex term of one obstacle whose gradient is (gx, gy): that gradient turned by +90 deg,
    times ``side`` * ``ratio`` (dimensionless, >= 0).

    Eq. 56 subtracts it, so side +1 drives the robot counter-clockwise about the obstacle: it passes
    the obstacle on its own right (keeps it on its left); side -1 clockwise (passes on its left).
    Its magnitude is ``ratio`` times the (saturated) radial one, and it is perpendicular to it.
    """
    return -side * ratio * gy, side * ratio * gx


def passing_side(robot_pose, obstacle, prefer_right_rad):
    """+1 (pass on the right, counter-clockwise) unless the obstacle lies more than
    ``prefer_right_rad`` to the right of the robot's heading, then -1 (pass on the left).

    The bias makes both robots of a near head-on encounter (each sees the other almost dead
    ahead) choose the same sense, so their vortex terms turn the pair about its midpoint.
    """
    bearing = angle_diff(math.atan2(obstacle.y_m - robot_pose[1], obstacle.x_m - robot_pose[0]),
                         robot_pose[2])                           # + = left of the heading
    return 1 if bearing >= -prefer_right_rad else -1


def total_gradient(robot_xy_m, obstacles: Iterable[Obstacle], max_slope_per_m,
                   gain=1.0, sides: Mapping[int, int] = None, vortex_ratio=0.0) -> Tuple[float, float, List[int]]:
    """Eq. 56: sum of the APF gradients (of gain * V) over all robots and static obstacles, plus
    the ``rotational`` term (``vortex_ratio``) of every obstacle whose key is in ``sides``
    (key -> +1 / -1); no ``sides``: the paper's field.

    Returns (sum dV/dx, sum dV/dy, keys of the obstacles whose activation region R holds the
    robot).
    """
    sides = sides or {}
    gx_sum, gy_sum, active = 0.0, 0.0, []
    for obstacle in obstacles:
        l_m = math.hypot(robot_xy_m[0] - obstacle.x_m, robot_xy_m[1] - obstacle.y_m)
        if l_m >= obstacle.R_m:
            continue
        gx, gy = gradient(robot_xy_m, obstacle, max_slope_per_m, gain)
        if obstacle.key in sides:
            tx, ty = rotational(gx, gy, sides[obstacle.key], vortex_ratio)
            gx, gy = gx + tx, gy + ty
        gx_sum += gx
        gy_sum += gy
        active.append(obstacle.key)
    return gx_sum, gy_sum, active
