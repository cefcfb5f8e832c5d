"""Geometry of the rviz markers (no ROS): activation circles and decimated paths.

``agv_lab.ros_node`` turns these point lists into visualization_msgs/Marker messages.
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common import config


@dataclass(frozen=True)
class MarkerParams:
    """config/markers.yaml, validated (see the file for meanings and units)."""
    rate_hz: float
    frame_id: str
    path_min_step_m: float
    path_max_points: int
    circle_segments: int
    detection_lifetime_s: float
    apf_r_param: str
    apf_R_param: str
    z_m: float
    log_throttle_s: float

    @staticmethod
    def from_dict(d):
        w = "markers"
        pos = config._positive
        return MarkerParams(pos(d, "rate_hz", w), str(config._get(d, "frame_id", w)), pos(d, "path_min_step_m", w),
                            int(pos(d, "path_max_points", w)), int(pos(d, "circle_segments", w)),
                            pos(d, "detection_lifetime_s", w), str(config._get(d, "apf_r_param", w)),
                            str(config._get(d, "apf_R_param", w)), config._get(d, "z_m", w, float),
                            pos(d, "log_throttle_s", w))


def circle_points(x_m, y_m, radius_m, segments):
    """Closed polygon (segments + 1 points) of a circle of radius_m around (x_m, y_m): [(x, y)] in m."""
    a = np.linspace(0.0, 2.0 * math.pi, int(segments) + 1)
    return [(x_m + radius_m * math.cos(t), y_m + radius_m * math.sin(t)) for t in a]


class PathBuffer:
    """A path that keeps a point only when it is min_step_m from the last one, at most max_points."""

    def __init__(self, min_step_m, max_points):
        self.min_step_m = min_step_m
        self.max_points = max_points
        self.points = []

    def add(self, x_m, y_m):
        """Append (x, y) if far enough from the last point; returns True when it was kept."""
        if not (math.isfinite(x_m) and math.isfinite(y_m)):
            return False
        if self.points and math.hypot(x_m - self.points[-1][0], y_m - self.points[-1][1]) < self.min_step_m:
            return False
        self.points.append((x_m, y_m))
        if len(self.points) > self.max_points:
            del self.points[0]
        return True
