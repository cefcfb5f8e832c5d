"""A constant-velocity Kalman filter per other robot, in map (beyond the paper; issue 22). No ROS.

The paper remembers where the camera last saw another robot. A robot that has driven on since is
not there any more, so each target here is a filterpy ``KalmanFilter`` on (x, y, vx, vy) (m, m/s):
- predict: constant velocity with white-noise acceleration of std ``accel_sigma_m_s2``
  (F = [[I, dt I], [0, I]], Q = filterpy's discrete white noise), so the position covariance
  grows while the target is unseen (by about sigma_v dt + accel dt^2 / 2);
- update: a position measurement (x, y) in map with its 2 x 2 covariance. From the camera that is
  the detection's ``global`` pose, the observer's EKF pose composed with the relative pose
  (``compose_covariance``: J_pose P_ekf J_pose' + R P_rel R'); from the network another robot's
  own EKF estimate and its covariance;
- a new track starts at rest with velocity std ``max_speed_m_s`` (unknown motion: its predicted
  position is then about the reachable-set bound of the last sighting), and the estimated speed is
  clamped to ``max_speed_m_s`` (no robot drives faster);
- a robot the scenario declares static has velocity 0 and no process noise: its covariance never
  grows and it is never forgotten (it cannot move: what the camera saw of it stays true, while the
  camera looks elsewhere for as long as it likes);
- a moving target not measured for ``memory_s`` is dropped (as the paper's memory of a sighting).

``TargetEstimate.margin_m`` = min(max_margin_m, n_sigma x the largest position std): the controller
grows the target's r and R of Eq. 50 by it (a bound on where the target can be).
"""
import math
from dataclasses import dataclass
from typing import Dict, Iterable, Optional

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import KalmanFilter


@dataclass(frozen=True)
class TrackerParams:
    accel_sigma_m_s2: float     # white-noise acceleration std of a moving target (CV model), m/s^2
    max_speed_m_s: float        # speed limit of any robot: initial velocity std and clamp, m/s
    memory_s: float             # a moving target unmeasured this long is dropped, s
    n_sigma: float              # margin = n_sigma x largest position std, dimensionless
    max_margin_m: float         # cap of the margin, m
    min_sigma_m: float          # floor of a measurement's position std (a zero covariance is not information), m


def tracker_params(control):
    """The TrackerParams of a params.ControlParams: speed bound its max_v (every robot has the same
    drive), memory obstacle_memory_s, margin cap stale_growth_max_m."""
    return TrackerParams(control.tracker_accel_sigma_m_s2, control.max_v_m_s, control.obstacle_memory_s,
                         control.tracker_n_sigma, control.stale_growth_max_m, control.tracker_min_sigma_m)


@dataclass(frozen=True)
class TargetEstimate:
    """A target's predicted state at a time: position (m), velocity (m/s), position covariance (m^2)."""
    robot_id: int
    x_m: float
    y_m: float
    vx_m_s: float
    vy_m_s: float
    covariance_xy: np.ndarray   # (2, 2)
    age_s: float                # since its last measurement
    static: bool
    margin_m: float             # growth of r and R (see module doc)

    @property
    def sigma_m(self):
        return largest_sigma_m(self.covariance_xy)


def largest_sigma_m(cov_xy):
    """Largest position std of a (2, 2) covariance (sqrt of its largest eigenvalue), m."""
    return math.sqrt(max(0.0, float(np.linalg.eigvalsh(cov_xy)[-1])))


def compose_covariance(observer_pose, observer_cov3, relative_xy, relative_cov2):
    """Map covariance (2, 2) of a point seen at ``relative_xy`` (observer's base_link) from an
    observer at ``observer_pose`` (x, y, theta) with pose covariance ``observer_cov3`` (3, 3):
    first-order propagation through p = t + R(theta) q (agv_common.transforms.compose2d)."""
    theta = observer_pose[2]
    c, s = math.cos(theta), math.sin(theta)
    qx, qy = relative_xy
    j_pose = np.array([[1.0, 0.0, -s * qx - c * qy], [0.0, 1.0, c * qx - s * qy]])
    rot = np.array([[c, -s], [s, c]])
    return j_pose @ np.asarray(observer_cov3, float) @ j_pose.T + rot @ np.asarray(relative_cov2, float) @ rot.T


class _Track:
    def __init__(self, robot_id, stamp_s, xy, cov_xy, static, params):
        self.robot_id = robot_id
        self.static = static
        self.params = params
        self.kf = KalmanFilter(dim_x=4, dim_z=2)
        self.kf.x = np.array([xy[0], xy[1], 0.0, 0.0])
        speed_var = 0.0 if static else params.max_speed_m_s ** 2
        self.kf.P = np.diag([0.0, 0.0, speed_var, speed_var])
        self.kf.P[:2, :2] = cov_xy
        self.kf.H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
        self.stamp_s = stamp_s

    def _model(self, dt_s):
        f = np.eye(4)
        f[0, 2] = f[1, 3] = dt_s
        if self.static:
            return f, np.zeros((4, 4))
        q = Q_discrete_white_noise(dim=2, dt=dt_s, var=self.params.accel_sigma_m_s2 ** 2, block_size=2,
                                   order_by_dim=False)
        return f, q

    def predicted(self, t_s):
        """(mean (4,), covariance (4, 4)) at ``t_s`` (>= the last measurement), the filter unchanged."""
        dt = max(0.0, t_s - self.stamp_s)
        f, q = self._model(dt)
        return f @ self.kf.x, f @ self.kf.P @ f.T + q

    def update(self, stamp_s, xy, cov_xy):
        dt = max(0.0, stamp_s - self.stamp_s)   # a measurement older than the track is applied at the track's time
        f, q = self._model(dt)
        self.kf.predict(F=f, Q=q)
        self.kf.update(np.asarray(xy, float), R=cov_xy)
        self._clamp_speed()
        self.stamp_s = max(self.stamp_s, stamp_s)

    def _clamp_speed(self):
        if self.static:
            self.kf.x[2:] = 0.0
            return
        speed = math.hypot(self.kf.x[2], self.kf.x[3])
        if speed > self.params.max_speed_m_s:
            self.kf.x[2:] *= self.params.max_speed_m_s / speed


class RobotTracker:
    """The tracks of every other robot this robot measured; ``update`` and ``estimates``."""

    def __init__(self, own_id: int, known_ids: Optional[Iterable[int]], static_ids: Iterable[int],
                 params: TrackerParams):
        """``known_ids`` None: any id but ``own_id`` is accepted (a caller that checked them already)."""
        self.own_id = int(own_id)
        self.known_ids = None if known_ids is None else frozenset(int(i) for i in known_ids)
        self.static_ids = frozenset(int(i) for i in static_ids)
        self.params = params
        self._tracks: Dict[int, _Track] = {}

    def _measurement_covariance(self, cov_xy):
        cov = np.asarray(cov_xy, float).reshape(2, 2)
        cov = 0.5 * (cov + cov.T)
        floor = self.params.min_sigma_m ** 2
        if not np.all(np.isfinite(cov)) or np.linalg.eigvalsh(cov)[0] < 0.0:
            return None
        return cov + floor * np.eye(2)

    def update(self, robot_id, x_m, y_m, cov_xy, stamp_s) -> Optional[str]:
        """Fuse a position measurement of ``robot_id``; returns the reason of a rejection, or None."""
        if robot_id == self.own_id:
            return "own id %d" % robot_id
        if self.known_ids is not None and robot_id not in self.known_ids:
            return "unknown robot id %r" % (robot_id,)
        if not (math.isfinite(x_m) and math.isfinite(y_m) and math.isfinite(stamp_s)):
            return "non-finite position of robot %d" % robot_id
        cov = self._measurement_covariance(cov_xy)
        if cov is None:
            return "invalid covariance of robot %d" % robot_id
        track = self._tracks.get(robot_id)
        if track is not None and self._expired(track, stamp_s):
            track = None     # forgotten: start again from this sighting
        if track is None:
            self._tracks[robot_id] = _Track(robot_id, stamp_s, (x_m, y_m), cov, robot_id in self.static_ids,
                                            self.params)
        else:
            track.update(stamp_s, (x_m, y_m), cov)
        return None

    def forget(self):
        """Drop every track (time went back: the old stamps belong to another timeline)."""
        self._tracks.clear()

    def estimates(self, now_s) -> Dict[int, TargetEstimate]:
        """Robot id -> its prediction at ``now_s``, for every track not forgotten."""
        return {robot_id: self._estimate(track, now_s) for robot_id, track in sorted(self._tracks.items())
                if not self._expired(track, now_s)}

    def _expired(self, track, t_s):
        return not track.static and t_s - track.stamp_s > self.params.memory_s

    def predict(self, robot_id, t_s) -> Optional[TargetEstimate]:
        """The prediction of ``robot_id``'s track at ``t_s`` however old (a look-ahead), or None."""
        track = self._tracks.get(robot_id)
        return None if track is None else self._estimate(track, t_s)

    def _estimate(self, track, t_s):
        mean, cov = track.predicted(t_s)
        cov_xy = cov[:2, :2]
        margin = min(self.params.max_margin_m, self.params.n_sigma * largest_sigma_m(cov_xy))
        return TargetEstimate(track.robot_id, float(mean[0]), float(mean[1]), float(mean[2]), float(mean[3]),
                              cov_xy, max(0.0, t_s - track.stamp_s), track.static, margin)
