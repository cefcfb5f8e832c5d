"""When a real team may start (ROS-free core of ``rosrun agv_bringup start``).

A robot is ready when its latest ``ekf/odom`` is recent (alive) and its pose is localized: the
1-sigma of x, y (m) and yaw (rad) from the odometry's pose covariance are at most the configured
limits. The start tool publishes ``/experiment/start`` only once every scenario robot is ready.
"""
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ReadinessParams:
    max_age_s: float            # ekf/odom older than this (clock time) is not alive
    max_position_std_m: float   # localized: sqrt(var x) and sqrt(var y) at most this
    max_yaw_std_rad: float      # localized: sqrt(var yaw) at most this


def pose_std(cov36):
    """(sigma_x m, sigma_y m, sigma_yaw rad) of a row-major 6x6 ROS pose covariance; NaN if invalid."""
    if len(cov36) != 36:
        return (math.nan,) * 3
    return tuple(math.sqrt(v) if math.isfinite(v) and v >= 0.0 else math.nan
                 for v in (cov36[0], cov36[7], cov36[35]))


def robot_problem(latest, now_s, params):
    """Why one robot is not ready yet (a short text), or None when it is.

    ``latest``: None (no ekf/odom yet) or (stamp_s, (sigma_x, sigma_y, sigma_yaw))."""
    if latest is None:
        return "no ekf/odom yet"
    stamp_s, (sx, sy, syaw) = latest
    age_s = now_s - stamp_s
    if age_s > params.max_age_s:
        return "ekf/odom is %.1f s old (alive: < %.1f s)" % (age_s, params.max_age_s)
    if not all(math.isfinite(v) for v in (sx, sy, syaw)):
        return "ekf/odom covariance is not valid"
    if max(sx, sy) > params.max_position_std_m or syaw > params.max_yaw_std_rad:
        return ("not localized: sigma x %.3f y %.3f m, yaw %.3f rad (limits %.3f m, %.3f rad)"
                % (sx, sy, syaw, params.max_position_std_m, params.max_yaw_std_rad))
    return None


def team_problems(latest_by_id, robot_ids, now_s, params):
    """{robot_id: reason} of every scenario robot not ready; empty when the team may start."""
    problems = {}
    for rid in robot_ids:
        reason = robot_problem(latest_by_id.get(rid), now_s, params)
        if reason is not None:
            problems[rid] = reason
    return problems
