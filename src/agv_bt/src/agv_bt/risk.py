"""Which robot matters: a risk score per tracked robot (beyond the paper; issue 22). No ROS.

The paper looks at the closest robot. What the controller needs to know is which robot it may
come close to next: for each other robot tracked from this robot's own camera
(agv_apf_control.robot_tracker, a constant-velocity Kalman filter per robot), over a horizon
tau in [0, ``horizon_s``] sampled every ``step_s``:

    clearance(tau) = max(|p_own(tau) - p_j(tau)| - n_sigma sigma_j(tau),
                         |p_own(tau) - p_j,last| - v_max (age_j + tau) - n_sigma sigma_j,last)

p_own: this robot's pose moved by its virtual leader's planned displacement (``OwnMotion``:
reference(t + tau) - reference(t), SPEC Sec. 10), or by its EKF velocity when no plan is known
(before the start, a static robot); p_j, sigma_j: the target's predicted position and largest
position std at now + tau (its uncertainty grows while unseen). Both distances are lower bounds of
the clearance and the larger one holds: the Kalman prediction's, and the reachable set's (the
target was at p_j,last, std sigma_j,last, when last seen ``age_j`` s ago and drives at most v_max,
the tracker's speed bound; 0 for a robot the scenario declares static). Without the second, the
white-noise acceleration's position std over an 8 s horizon (about 4 m at 0.3 m/s^2) made every
moving robot ever seen score 10-30 m. Then

    score_j = (reach_m - min_tau clearance(tau)) + staleness_m_per_s x age_j

(m): the deeper a robot can come inside ``reach_m`` (the control's R) within the horizon, and the
longer it has gone unseen, the more it matters. The camera looks at the highest score.

A robot never seen is not tracked; where one could be is bounded by the camera's coverage memory
(agv_bt.search: in sector k, at least c_k away, approaching at up to v_u). Scored the same way,
with the nearest such robot as the prediction (u_k the sector's centre direction):

    clearance_k(tau) = max(contact, c_k - v_u tau) - d_own(tau) . u_k
    score_k = reach_m - min_tau clearance_k(tau)

d_own(tau): this robot's planned displacement (OwnMotion), so the sectors the robot is driving
into score higher; no staleness term (c_k already shrinks with the sector's age). Only the
sectors the search can look at (aimable, not empty) are scored.
"""
import math
from dataclasses import dataclass
from typing import Dict, Optional

from agv_apf_control.robot_tracker import largest_sigma_m


@dataclass(frozen=True)
class RiskParams:
    horizon_s: float            # look-ahead of the closest approach, s
    step_s: float               # sampling of the horizon, s
    n_sigma: float              # target position stds subtracted from the distance
    reach_m: float              # distance that starts to matter (the control's R), m
    staleness_m_per_s: float    # score added per s since the target was last seen, m/s


class OwnMotion:
    """This robot's planned displacement over the next tau s (map, m).

    ``plan``: agv_apf_control.virtual_robot.VirtualRobot (or None); ``start_s``: the start signal's
    time (or None). A plan before its start signal counts from its beginning, as if the robot started
    now (it will drive exactly that once started: before it, the first sweeps and scores look along the
    path, not all around alike). Without a plan, the robot is assumed to keep its EKF velocity
    ``velocity_xy``.
    """

    def __init__(self, plan=None, start_s: Optional[float] = None, velocity_xy=(0.0, 0.0)):
        self.plan = plan
        self.start_s = start_s
        self.velocity_xy = velocity_xy

    def displacement(self, now_s, tau_s):
        if self.plan is None:
            return (self.velocity_xy[0] * tau_s, self.velocity_xy[1] * tau_s)
        t = 0.0 if self.start_s is None else now_s - self.start_s
        a, b = self.plan.reference(t), self.plan.reference(t + tau_s)
        return (b.x_m - a.x_m, b.y_m - a.y_m)


def min_clearance_m(pose, own_motion, tracker, robot_id, now_s, params):
    """min over the horizon of clearance(tau) (module doc) for ``robot_id``, or None if not tracked."""
    now = tracker.predict(robot_id, now_s)
    if now is None:
        return None
    last = tracker.predict(robot_id, now_s - now.age_s)        # the filtered position at its last sighting
    speed = 0.0 if now.static else tracker.params.max_speed_m_s
    last_margin = params.n_sigma * largest_sigma_m(last.covariance_xy)
    best = math.inf
    steps = int(math.floor(params.horizon_s / params.step_s + 1e-9))
    for k in range(steps + 1):
        tau = k * params.step_s
        e = tracker.predict(robot_id, now_s + tau)
        dx, dy = own_motion.displacement(now_s, tau)
        x, y = pose[0] + dx, pose[1] + dy
        predicted = math.hypot(x - e.x_m, y - e.y_m) - params.n_sigma * largest_sigma_m(e.covariance_xy)
        reachable = math.hypot(x - last.x_m, y - last.y_m) - speed * (now.age_s + tau) - last_margin
        best = min(best, max(predicted, reachable))
    return best


def risk_scores(pose, own_motion, tracker, now_s, params, ids=None) -> Dict[int, float]:
    """Robot id -> score (module doc) of every tracked robot (of ``ids`` when given)."""
    if pose is None:
        return {}
    scores = {}
    for robot_id, e in tracker.estimates(now_s).items():
        if ids is not None and robot_id not in ids:
            continue
        clearance = min_clearance_m(pose, own_motion, tracker, robot_id, now_s, params)
        scores[robot_id] = (params.reach_m - clearance) + params.staleness_m_per_s * e.age_s
    return scores


def unseen_sector_scores(pose, own_motion, coverage, now_s, params, limits_rad) -> Dict[int, float]:
    """Sector index -> score_k (module doc) of every candidate sector of ``coverage`` (agv_bt.search)."""
    if pose is None or coverage is None:
        return {}
    cp = coverage.params
    steps = int(math.floor(params.horizon_s / params.step_s + 1e-9))
    moves = [(k * params.step_s, own_motion.displacement(now_s, k * params.step_s)) for k in range(steps + 1)]
    scores = {}
    for k in coverage.candidates(pose, now_s, limits_rad):
        c = coverage.clear_m(k, now_s)
        ux, uy = math.cos(coverage.centre_rad(k)), math.sin(coverage.centre_rad(k))
        clearance = min(max(cp.contact_m, c - cp.unknown_speed_m_s * tau) - (dx * ux + dy * uy)
                        for tau, (dx, dy) in moves)
        scores[k] = params.reach_m - clearance
    return scores


def unswept_score_at_rest_m(params, coverage):
    """score_k of a sector never swept (c_k = contact) while this robot's own motion is 0: a higher score
    means its plan drives towards the sector within the horizon (``unseen_sector_scores``), m."""
    return params.reach_m - coverage.params.contact_m
