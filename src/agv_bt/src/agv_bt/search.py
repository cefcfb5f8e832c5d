"""Where an unseen robot could come from: the camera's coverage memory (beyond the paper; issue 22). No ROS.

The tree only ranks robots it has seen; a robot that never came into the camera's view is
unknown to it. The coverage memory splits the directions around this robot into ``sectors``
equal map-bearing sectors (sector k centred on bearing 2 pi k / sectors, rad, in map) and keeps,
per sector, when the camera last *swept* it: the whole sector lay inside the camera's horizontal
field of view (shrunk by ``fov_margin_rad`` on each side) for at least ``dwell_s`` without a break
(several images at 15 Hz, so a slew past it does not count). A device within
``detection_range_m`` of the camera in a swept sector is detected (agv_aruco's measured device
detection rate is 1.00 up to 2.5 m), so at the sweep no unknown robot was nearer than that there.

The bound on an unknown robot (agv_bt.risk.unseen_sector_scores turns it into a risk score):
since the sweep it can have come ``unknown_speed_m_s`` per s closer, so it is at least

    c_k(t) = max(contact_m, detection_range_m - unknown_speed_m_s (t - t_swept_k))

away in sector k (contact_m = two body radii: no robot is nearer); a sector never swept has
c_k = contact_m (it could be right there). The robot's own motion is not folded into c_k: it is
small against the range over one sweep period (0.05-0.07 m/s against 2.5 m), and the risk score
adds the own planned motion over the horizon.

A sector is *empty* when the arena (shrunk by one body radius: the centres of robots stay inside
it) ends nearer than c_k along the sector's edges and centre: no unknown robot fits there (the
landmark wall behind a robot near it). A sector is *aimable* when the camera can take all of it
in view inside the servo range. Only aimable, non-empty sectors are candidates of the search.
"""
import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

from agv_common.angles import angle_diff, wrap_angle


@dataclass(frozen=True)
class CoverageParams:
    sectors: int                # map-bearing sectors around the robot
    detection_range_m: float    # a device nearer than this in a swept sector is detected, m
    unknown_speed_m_s: float    # how fast an unseen robot may approach, m/s
    dwell_s: float              # a sector inside the view this long without a break is swept, s
    fov_margin_rad: float       # the view's half angle used is the camera's minus this, rad
    half_fov_rad: float         # the camera's horizontal half field of view, rad (from the intrinsics)
    contact_m: float            # two body radii: an unknown robot is at least this far, m

    @property
    def width_rad(self):
        return 2.0 * math.pi / self.sectors

    @property
    def usable_half_fov_rad(self):
        return self.half_fov_rad - self.fov_margin_rad


def half_fov_rad(camera):
    """Horizontal half field of view of ``agv_common.config.Camera`` (the narrower side of the principal point)."""
    return math.atan(min(camera.cx_px, camera.width_px - camera.cx_px) / camera.fx_px)


def ray_to_box_m(x, y, bearing_rad, box):
    """Distance (m) from (x, y) along ``bearing_rad`` to the edge of ``box`` (x_min, x_max, y_min, y_max);
    0 when the point is outside the box."""
    x_min, x_max, y_min, y_max = box
    if not (x_min <= x <= x_max and y_min <= y <= y_max):
        return 0.0
    c, s = math.cos(bearing_rad), math.sin(bearing_rad)
    best = math.inf
    if c > 1e-12:
        best = min(best, (x_max - x) / c)
    elif c < -1e-12:
        best = min(best, (x_min - x) / c)
    if s > 1e-12:
        best = min(best, (y_max - y) / s)
    elif s < -1e-12:
        best = min(best, (y_min - y) / s)
    return best


class Coverage:
    """Per sector: when it was last swept, and since when it has been in view (module doc)."""

    def __init__(self, params: CoverageParams, free_box: Optional[Tuple[float, float, float, float]] = None):
        """``free_box``: (x_min, x_max, y_min, y_max) where a robot's centre can be (the arena shrunk by one
        body radius), m, or None (no bound: no sector is empty)."""
        if params.usable_half_fov_rad * 2.0 < params.width_rad:
            raise ValueError("a sector (%.3f rad) is wider than the usable view (%.3f rad): raise search.sectors"
                             % (params.width_rad, 2.0 * params.usable_half_fov_rad))
        self.params = params
        self.free_box = free_box
        self.swept_s: List[Optional[float]] = [None] * params.sectors
        self.in_view_since_s: List[Optional[float]] = [None] * params.sectors

    def forget(self):
        self.swept_s = [None] * self.params.sectors
        self.in_view_since_s = [None] * self.params.sectors

    def centre_rad(self, k):
        return wrap_angle(k * self.params.width_rad)

    def in_view(self, k, camera_bearing_rad):
        """Sector k wholly inside the usable view of a camera looking along ``camera_bearing_rad`` (map)."""
        off = abs(angle_diff(self.centre_rad(k), camera_bearing_rad))
        return off + 0.5 * self.params.width_rad <= self.params.usable_half_fov_rad

    def observe(self, now_s, pose, theta_p_rad):
        """The camera looked along pose theta + theta_p at ``now_s`` (one tick); None inputs: nothing seen."""
        if pose is None or theta_p_rad is None:
            self.in_view_since_s = [None] * self.params.sectors
            return
        heading = pose[2] + theta_p_rad
        for k in range(self.params.sectors):
            if not self.in_view(k, heading):
                self.in_view_since_s[k] = None
                continue
            if self.in_view_since_s[k] is None or self.in_view_since_s[k] > now_s:
                self.in_view_since_s[k] = now_s
            if now_s - self.in_view_since_s[k] >= self.params.dwell_s - 1e-9:
                self.swept_s[k] = now_s

    def clear_m(self, k, now_s):
        """c_k(now): an unknown robot in sector k is at least this far, m (module doc)."""
        p = self.params
        if self.swept_s[k] is None:
            return p.contact_m
        return max(p.contact_m, p.detection_range_m - p.unknown_speed_m_s * max(0.0, now_s - self.swept_s[k]))

    def empty(self, k, pose, now_s):
        """No unknown robot fits in sector k: the free box ends nearer than c_k along its edges and centre."""
        if self.free_box is None:
            return False
        c = self.clear_m(k, now_s)
        half = 0.5 * self.params.width_rad
        return all(ray_to_box_m(pose[0], pose[1], self.centre_rad(k) + d, self.free_box) < c
                   for d in (-half, 0.0, half))

    def aimable(self, k, pose, limits_rad):
        """The camera can hold all of sector k in view with the platform inside ``limits_rad`` (min, max)."""
        rel = angle_diff(self.centre_rad(k), pose[2])
        slack = self.params.usable_half_fov_rad - 0.5 * self.params.width_rad
        return limits_rad[0] - slack <= rel <= limits_rad[1] + slack

    def candidates(self, pose, now_s, limits_rad):
        """The sectors the search may look at: aimable and not empty."""
        if pose is None:
            return []
        return [k for k in range(self.params.sectors)
                if self.aimable(k, pose, limits_rad) and not self.empty(k, pose, now_s)]
