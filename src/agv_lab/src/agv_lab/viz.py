"""Geometry of the rviz markers (no ROS): activation circles and decimated paths.

``agv_lab.ros_node`` turns these point lists into visualization_msgs/Marker messages.
"""
import math
from dataclasses import dataclass

import numpy as np

from agv_common import schema
from agv_common.schema import integer, ranged, text

INF = math.inf


@dataclass(frozen=True)
class MarkerParams:
    """config/markers.yaml as its schema (agv_common.schema; the file has meanings and units). Every key
    is required; an unknown one is refused with the nearest declared name."""
    rate_hz: float = ranged("Hz", 0.0, INF, "MarkerArray publishing rate", min_open=True, default=5.0)
    frame_id: str = text("frame of every marker", default="map")
    path_min_step_m: float = ranged("m", 0.0, INF, "a path keeps a point this far from the last", min_open=True,
                                    default=0.01)
    path_max_points: int = integer("points", 1, INF, "longest path kept per robot and kind", default=3000)
    circle_segments: int = integer("1", 3, INF, "polygon segments of an activation circle", default=72)
    detection_lifetime_s: float = ranged("s", 0.0, INF, "a detection's marker lives this long", min_open=True,
                                         default=0.5)
    apf_r_param: str = text("where r (Eq. 50) is found, relative to a moving robot's namespace",
                            default="control/r_m")
    apf_R_param: str = text("where R (Eq. 50) is found, same", default="control/R_m")
    z_m: float = ranged("m", -INF, INF, "height of circles and paths above the floor", default=0.01)
    log_throttle_s: float = ranged("s", 0.0, INF, "period of repeated warnings", min_open=True, default=5.0)

    @staticmethod
    def from_dict(d):
        return schema.read(MarkerParams, d, require_all=True)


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
