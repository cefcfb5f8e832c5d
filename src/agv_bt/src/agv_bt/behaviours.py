"""The leaves of the perception tree (SPEC Sec. 11, paper Fig. 2), no ROS.

Each leaf reads its inputs from the blackboard (``agv_bt.inputs``), never from ROS, and the
actions write the platform goal and their own name there. Time is the blackboard's ``now_s``, so
a fake clock drives them in tests exactly as ROS time does on a robot.
"""
import math

import py_trees
from py_trees.common import Status

from agv_common.angles import angle_diff

from agv_bt import inputs
from agv_bt.aiming import aim_angle, candidate_aims, landmark_aim, point_in_base
from agv_bt.pid import PlatformPid, clamp
from agv_bt.risk import risk_scores, unseen_sector_scores, unswept_score_at_rest_m

LOOK_LANDMARKS = "Look towards Landmarks"
LOOK_CLOSEST_ROBOT = "Look towards Closest Robot"
LOOK_STRAIGHT = "Look straight"
ROBOT_DETECTED = "Robot Detected = 1"
NO_ROBOT_DETECTED = "Robot Detected = 0"
UNSEEN_AT_RISK = "Unseen Sector at Risk"
LOOK_UNSEEN = "Look towards Unseen Sector"
SCORE_TIE_M = 0.05        # search: sectors scoring within this of the best count as equal (nearest to the camera wins)
STRAIGHT_ANGLE_RAD = 0.0  # "look straight" is theta_p = 0 by definition (SPEC Secs. 2, 11)
TIME_EPSILON_S = 1e-6     # float tolerance of "held for duration_s" (stamps like 10.1 are not exact)


class _Action(py_trees.behaviour.Behaviour):
    """An action that holds for ``duration_s`` (measured on the blackboard clock) and publishes a goal."""

    duration_key = None    # the BtParams field of duration_s when it is live-tunable

    def __init__(self, name, duration_s, namespace=inputs.NAMESPACE):
        super().__init__(name=name)
        self.duration_s = duration_s
        self.start_s = None
        self.bb = inputs.blackboard_client(name, read=inputs.INPUT_KEYS, write=inputs.OUTPUT_KEYS, namespace=namespace)

    def initialise(self):
        self.start_s = self.bb.get(inputs.NOW)

    def retune(self, params):
        """Live parameters (PerceptionTree.retune): the phase length named ``duration_key`` and a PID's gains;
        a running phase keeps its start (a shorter length can end it at the next tick)."""
        if self.duration_key is not None:
            self.duration_s = getattr(params, self.duration_key)
        if getattr(self, "pid", None) is not None:
            self.pid.gains = params.pid

    def elapsed_s(self):
        return self.bb.get(inputs.NOW) - self.start_s

    def publish(self, goal_rad):
        self.bb.set(inputs.GOAL, goal_rad)
        self.bb.set(inputs.ACTIVE, self.name)

    def done(self):
        return self.elapsed_s() >= self.duration_s - TIME_EPSILON_S


class LookTowardsLandmarks(_Action):
    """Aim at the best placed landmark inside the servo range (``aiming``) and hold it.

    The landmark chosen at the first tick of the phase is kept while it stays a candidate, so
    the platform does not swing between two landmarks that are about equally well placed.
    Length: ``target_policy: closest`` (the paper) ``landmarks_duration_s``. ``risk``: at least
    ``landmarks_min_duration_s`` with the platform on the landmark (counted from the first tick the
    measured platform angle is within ``landmark_on_target_rad`` of the goal: a slew of up to 1 s at
    3 rad/s from a robot on the other side is not time spent seeing the landmark), then it ends as soon
    as the EKF position std is at most
    ``landmark_sigma_m`` (the need is met) or a remembered robot's risk score reaches
    ``risk_yield_m`` (a robot matters more now), with the search (``search.enabled``) also an
    unseen sector's score (agv_bt.risk.unseen_sector_scores), at the latest after ``landmarks_duration_s``;
    it ends at once when no landmark is a candidate (none reachable inside the servo range, near and square
    enough, and fitting the image whole: there is nothing to gain), where ``closest`` turns the platform
    towards the nearest landmark, clamped to the servo range, for its whole length.
    """

    duration_key = "landmarks_duration_s"

    def __init__(self, params, landmarks, hardware, limits_rad, namespace=inputs.NAMESPACE, diamond_side_m=None):
        super().__init__(LOOK_LANDMARKS, params.landmarks_duration_s, namespace)
        self.params = params
        self.landmarks = tuple(landmarks)
        self.diamond_side_m = diamond_side_m      # None: no check that the diamond fits the image
        self.hardware = hardware
        self.limits_rad = limits_rad
        self.landmark_id = None

    def initialise(self):
        super().initialise()
        self.landmark_id = None
        self.on_target_s = None

    def update(self):
        pose = self.bb.get(inputs.POSE)
        theta_now = self.bb.get(inputs.PLATFORM_ANGLE)
        if pose is None or not self.landmarks:
            self.publish(STRAIGHT_ANGLE_RAD if theta_now is None else theta_now)
            self.feedback_message = "no pose or no landmark: holding the platform"
        else:
            goal = self._goal(pose)
            if goal is None:
                return Status.SUCCESS
            self.publish(goal)
            if self.on_target_s is None and theta_now is not None \
                    and abs(theta_now - goal) <= self.params.landmark_on_target_rad:
                self.on_target_s = self.bb.get(inputs.NOW)
        return Status.SUCCESS if self.done() or self._enough() else Status.RUNNING

    def _enough(self):
        """Risk policy: the minimum held and the EKF satisfied or a robot at risk (class doc)."""
        p = self.params
        if p.target_policy != "risk" or self.on_target_s is None \
                or self.bb.get(inputs.NOW) - self.on_target_s < p.landmarks_min_duration_s - TIME_EPSILON_S:
            return False
        sigma = self.bb.get(inputs.POSE_SIGMA)
        if sigma is not None and sigma <= p.landmark_sigma_m:
            self.feedback_message = "EKF std %.3f m <= %.3f m: enough" % (sigma, p.landmark_sigma_m)
            return True
        scores = remembered_scores(self.bb, p)
        if scores and max(scores.values()) >= p.risk_yield_m:
            self.feedback_message = "robot %d at risk %.2f m: yielding" % max((v, k) for k, v in scores.items())[::-1]
            return True
        sectors = sector_scores(self.bb, p, self.limits_rad) if p.searching else {}
        if sectors and max(sectors.values()) >= p.risk_yield_m:
            self.feedback_message = "unseen sector at risk %.2f m: yielding" % max(sectors.values())
            return True
        return False

    def _goal(self, pose):
        p = self.params
        aims = candidate_aims(pose, self.landmarks, self.hardware, self.limits_rad,
                              p.landmark_max_distance_m, p.landmark_max_view_angle_rad, self.diamond_side_m,
                              p.landmark_fit_margin_px)
        if aims:
            kept = [a for a in aims if a.landmark_id == self.landmark_id]
            aim = kept[0] if kept else aims[0]
            self.landmark_id = aim.landmark_id
            self.feedback_message = "landmark %d at theta_p %.3f rad" % (aim.landmark_id, aim.theta_p_rad)
            return aim.theta_p_rad
        self.landmark_id = None
        if p.target_policy == "risk":
            self.feedback_message = "no landmark can be seen whole from here: nothing to gain, the phase ends"
            return None
        nearest = min((landmark_aim(pose, lm, self.hardware) for lm in self.landmarks), key=lambda a: a.distance_m)
        self.feedback_message = "no landmark in view: nearest (%d) clamped" % nearest.landmark_id
        return clamp(nearest.theta_p_rad, *self.limits_rad)


class LookStraight(_Action):
    """theta_p = 0 for ``straight_duration_s``."""

    duration_key = "straight_duration_s"

    def __init__(self, params, namespace=inputs.NAMESPACE):
        super().__init__(LOOK_STRAIGHT, params.straight_duration_s, namespace)

    def update(self):
        self.publish(STRAIGHT_ANGLE_RAD)
        self.feedback_message = "looking straight"
        return Status.SUCCESS if self.done() else Status.RUNNING


class LookTowardsClosestRobot(_Action):
    """PID (SPEC Sec. 8) on the bearing of the robot that matters; FAILURE once it is lost.

    The target, chosen when the action starts among the remembered robots: ``target_policy:
    risk`` the one of the highest risk score (agv_bt.risk: predicted closest approach within the
    horizon, its uncertainty, its staleness; the closest one when none is tracked yet);
    ``closest`` (the paper) the closest one (distance from this robot's pose to where it was seen,
    else its distance when seen). It stays the target until
    SUCCESS (``track_duration_s``) or FAILURE. While its last sighting is fresh (at most
    ``robot_lost_timeout_s`` old) the PID follows its bearing. When the action starts with a
    stale sighting (the robot was seen before the camera turned away), the platform first aims
    at its remembered map position, for up to ``reacquire_timeout_s``; ``risk`` aims at the tracker's
    prediction instead and sweeps across its uncertainty (``reacquire.n_sigma`` position stds as seen
    from here, at most ``reacquire.sweep_max_rad`` either side, at ``reacquire.sweep_rate_rad_s``): a
    robot that turned while unseen is off its constant-velocity prediction by up to that uncertainty
    (head_on: 0.4 m at 0.7 m after a 3 s landmark phase, outside the view). FAILURE when the robot is
    not found in time, or once found, when it is not seen for ``robot_lost_timeout_s``
    (the robot disappeared mid-track). The lost robot is then forgotten
    (blackboard ``lost``), so "Robot Detected" reads 0 unless another robot is remembered.
    """

    duration_key = "track_duration_s"

    def __init__(self, params, limits_rad, hardware, namespace=inputs.NAMESPACE):
        super().__init__(LOOK_CLOSEST_ROBOT, params.track_duration_s, namespace)
        self.params = params
        self.limits_rad = limits_rad
        self.hardware = hardware
        self.device_height_m = hardware.hexagon.center_z_m   # the other robot's markers (same hardware)
        self.pid = PlatformPid(params.pid, *limits_rad)
        self.target_id = None
        self.acquired = False      # seen (fresh) since this action started: from then on, no reacquiring
        self.sweep_amplitude_rad = None   # risk: the reacquiring sweep's half-width, set at its first tick
        self.target_since_s = None        # when the current target was chosen (the phase start, or a switch)
        self.sweep_start_s = None         # risk: when the platform first reached the prediction (the sweep's start)

    def initialise(self):
        super().initialise()
        self._new_target()
        candidates = remembered_robots(self.bb, self.params.detection_memory_s)
        pose = self.bb.get(inputs.POSE)
        scores = remembered_scores(self.bb, self.params) if self.params.target_policy == "risk" else {}
        if scores:
            self.target_id = max(scores, key=lambda robot_id: (scores[robot_id], -robot_id))
            self.feedback_message = "robot %d: highest risk %.2f m" % (self.target_id, scores[self.target_id])
            return
        closest = min(candidates.values(), key=lambda s: robot_distance(pose, s)) if candidates else None
        self.target_id = None if closest is None else closest.robot_id

    def _new_target(self, robot_id=None):
        """Start following a target: no PID history, not acquired yet, the reacquire time from now."""
        self.pid.reset()
        self.acquired = False
        self.sweep_amplitude_rad = None
        self.sweep_start_s = None
        self.target_since_s = self.bb.get(inputs.NOW)
        if robot_id is not None:
            self.target_id = robot_id

    def _switch(self):
        """Risk policy with ``track_switching``: after ``track_switch_dwell_s`` on the target, switch to another
        remembered robot whose risk score is at least ``track_switch_margin_m`` above the target's (a second
        threat whose prediction grew stale while the camera held the first; the margin and dwell keep two
        about equal ones from taking turns every tick). Returns the new target's id or None."""
        p = self.params
        if p.target_policy != "risk" or not p.track_switching or not self.acquired \
                or self.bb.get(inputs.NOW) - self.target_since_s < p.track_switch_dwell_s - TIME_EPSILON_S:
            return None
        scores = remembered_scores(self.bb, p)
        if not scores:
            return None
        best = max(scores, key=lambda robot_id: (scores[robot_id], -robot_id))
        if best == self.target_id or scores[best] < scores.get(self.target_id, -math.inf) + p.track_switch_margin_m:
            return None
        return best

    def update(self):
        now = self.bb.get(inputs.NOW)
        switch_to = self._switch()
        if switch_to is not None:
            self.feedback_message = "switching from robot %d to robot %d: higher risk" % (self.target_id, switch_to)
            self._new_target(switch_to)
        sighting = self.bb.get(inputs.SIGHTINGS).get(self.target_id)
        if sighting is not None and now - sighting.stamp_s <= self.params.robot_lost_timeout_s:
            self.acquired = True
            self.publish(self._track(sighting))
        elif sighting is not None and not self.acquired \
                and now - self.target_since_s <= self.params.reacquire_timeout_s and self._can_aim(sighting):
            self.pid.reset()
            self.publish(self._reacquire(sighting))
        else:
            self.feedback_message = "robot %s lost" % self.target_id
            if sighting is not None:
                lost = dict(self.bb.get(inputs.LOST))
                lost[self.target_id] = sighting.stamp_s
                self.bb.set(inputs.LOST, lost)
            return Status.FAILURE
        return Status.SUCCESS if self.done() else Status.RUNNING

    def _track(self, sighting):
        theta_p = sighting.theta_p_rad
        if theta_p is None:
            theta_p = self.bb.get(inputs.PLATFORM_ANGLE)
        theta_p = STRAIGHT_ANGLE_RAD if theta_p is None else theta_p
        self.feedback_message = "tracking robot %d, bearing %.3f rad" % (self.target_id, sighting.bearing_rad)
        return self.pid.update(sighting.bearing_rad, theta_p, sighting.stamp_s)

    def _can_aim(self, sighting):
        return sighting.position_map is not None and self.bb.get(inputs.POSE) is not None

    def _reacquire(self, sighting):
        pose = self.bb.get(inputs.POSE)
        x, y = sighting.position_map
        estimate = None
        if self.params.target_policy == "risk" and self.bb.get(inputs.TRACKER) is not None:
            estimate = self.bb.get(inputs.TRACKER).predict(self.target_id, self.bb.get(inputs.NOW))
        if estimate is None:
            point = point_in_base(pose, (x, y, self.device_height_m))
            self.feedback_message = "turning to robot %d, last seen at (%.2f, %.2f)" % (self.target_id, x, y)
            return clamp(aim_angle(point, self.hardware), *self.limits_rad)
        point = point_in_base(pose, (estimate.x_m, estimate.y_m, self.device_height_m))
        centre = clamp(aim_angle(point, self.hardware), *self.limits_rad)
        now, theta_now = self.bb.get(inputs.NOW), self.bb.get(inputs.PLATFORM_ANGLE)
        if self.sweep_start_s is None:
            # the sweep starts once the platform is on the prediction: a wave started during the slew from the
            # landmarks would pull the goal away before the camera ever looked where the robot most likely is
            if theta_now is None or abs(angle_diff(theta_now, centre)) > self.params.landmark_on_target_rad:
                self.feedback_message = "turning to robot %d, predicted at (%.2f, %.2f)" % (
                    self.target_id, estimate.x_m, estimate.y_m)
                return centre
            self.sweep_start_s = now
            # fixed for the sweep: a growing half-width would make the wave jump
            self.sweep_amplitude_rad = sweep_amplitude_rad(estimate.sigma_m, math.hypot(point[0], point[1]),
                                                           self.params.reacquire)
        offset = triangle_wave((now - self.sweep_start_s) * self.params.reacquire.sweep_rate_rad_s,
                               self.sweep_amplitude_rad)
        self.feedback_message = "turning to robot %d, predicted at (%.2f, %.2f) +- %.2f m: sweep +-%.2f rad" % (
            self.target_id, estimate.x_m, estimate.y_m, estimate.sigma_m, self.sweep_amplitude_rad)
        return clamp(centre + offset, *self.limits_rad)

    def terminate(self, new_status):
        self.pid.reset()


def sweep_amplitude_rad(sigma_m, distance_m, params):
    """Half-width (rad) of the reacquiring sweep: the angle ``params.n_sigma`` position stds subtend at the
    predicted distance, at most ``params.sweep_max_rad`` (0 for a well-known target)."""
    return min(params.sweep_max_rad, math.atan2(params.n_sigma * sigma_m, max(distance_m, 1e-6)))


def triangle_wave(travel_rad, amplitude_rad):
    """Offset (rad) after ``travel_rad`` of platform travel on 0 -> +A -> -A -> 0 -> ... (A = ``amplitude_rad``)."""
    if amplitude_rad <= 0.0:
        return 0.0
    u = math.fmod(travel_rad, 4.0 * amplitude_rad)
    if u < amplitude_rad:
        return u
    if u < 3.0 * amplitude_rad:
        return 2.0 * amplitude_rad - u
    return u - 4.0 * amplitude_rad


def remembered_robots(bb, memory_s):
    """Robots seen within ``memory_s`` and not lost since (robot_id -> DeviceSighting)."""
    return inputs.remembered(bb.get(inputs.SIGHTINGS), bb.get(inputs.LOST), bb.get(inputs.NOW), memory_s)


def remembered_scores(bb, params):
    """Risk score (agv_bt.risk) of every remembered robot the tracker knows (robot_id -> m)."""
    remembered = remembered_robots(bb, params.detection_memory_s)
    return risk_scores(bb.get(inputs.POSE), bb.get(inputs.OWN_MOTION), bb.get(inputs.TRACKER), bb.get(inputs.NOW),
                       params.risk, ids=set(remembered))


def sector_scores(bb, params, limits_rad):
    """Risk score of every sector the search may look at (agv_bt.risk.unseen_sector_scores; sector -> m)."""
    return unseen_sector_scores(bb.get(inputs.POSE), bb.get(inputs.OWN_MOTION), bb.get(inputs.COVERAGE),
                                bb.get(inputs.NOW), params.risk, limits_rad)


def sectors_due(bb, params, limits_rad):
    """The sectors to sweep (sector -> score, m): score >= ``risk_yield_m`` and either above the highest
    remembered robot's score, or never swept with this robot's own plan driving towards it within the
    horizon (its score above agv_bt.risk.unswept_score_at_rest_m). Such a sector
    may hold a robot right on the path, and one sweep costs a slew and ``search.dwell_s``; without this,
    a robot tracked nearby from the start (its score stays high: it can reach this one within the
    horizon) kept the camera off the rest, and a static robot on the path was first seen at 0.5 m
    (crossing_45_static). Sectors beside or behind the plan, and all of a static robot's, wait their
    turn by score (their first sweeps would only delay the tracking)."""
    robots = remembered_scores(bb, params)
    robot_best = max(robots.values()) if robots else -math.inf
    coverage = bb.get(inputs.COVERAGE)
    ahead = unswept_score_at_rest_m(params.risk, coverage) + 1e-9      # float noise of the own motion 0
    return {k: v for k, v in sector_scores(bb, params, limits_rad).items()
            if v >= params.risk_yield_m and (v > robot_best or (coverage.swept_s[k] is None and v > ahead))}


class UnseenSectorAtRisk(py_trees.behaviour.Behaviour):
    """Condition "Unseen Sector at Risk" (search, beyond the paper): some sector where a robot not seen yet
    could be matters more than every remembered robot (``sectors_due``)."""

    def __init__(self, params, limits_rad, namespace=inputs.NAMESPACE):
        super().__init__(name=UNSEEN_AT_RISK)
        self.params = params
        self.limits_rad = limits_rad
        self.bb = inputs.blackboard_client(self.name, read=inputs.INPUT_KEYS + (inputs.LOST,), namespace=namespace)

    def update(self):
        due = sectors_due(self.bb, self.params, self.limits_rad)
        self.feedback_message = "sectors due: %s" % sorted(due)
        return Status.SUCCESS if due else Status.FAILURE


class LookTowardsUnseenSector(_Action):
    """Sweep the sectors due (``sectors_due``): aim the camera at the centre of the highest-scoring one
    (of those within ``SCORE_TIE_M`` of it, the one nearest the camera's bearing) until the coverage memory
    counts it swept, then the next one. SUCCESS when no sector is due any more, or after
    ``search.max_duration_s``. A robot found meanwhile enters the tracker and competes from then on.
    """

    def __init__(self, params, limits_rad, hardware, namespace=inputs.NAMESPACE):
        super().__init__(LOOK_UNSEEN, params.search.max_duration_s, namespace)
        self.params = params
        self.limits_rad = limits_rad
        self.hardware = hardware
        self.sector = None
        self.swept_before = None

    def initialise(self):
        super().initialise()
        self.sector = None

    def update(self):
        coverage = self.bb.get(inputs.COVERAGE)
        pose = self.bb.get(inputs.POSE)
        if self.sector is not None and coverage.swept_s[self.sector] != self.swept_before:
            self.sector = None                                   # swept: on to the next one
        due = sectors_due(self.bb, self.params, self.limits_rad)
        if self.sector is not None and self.sector not in due:
            self.sector = None
        if self.sector is None and due:
            self.sector = self._choose(due, coverage, pose)
            self.swept_before = coverage.swept_s[self.sector]
        if self.sector is None or self.done():
            theta_now = self.bb.get(inputs.PLATFORM_ANGLE)
            self.publish(STRAIGHT_ANGLE_RAD if theta_now is None else theta_now)
            self.feedback_message = "no sector due" if self.sector is None else "search time over"
            return Status.SUCCESS
        self.publish(self._aim(coverage, pose))
        self.feedback_message = "sector %d (bearing %.2f rad), score %.2f m" % (
            self.sector, coverage.centre_rad(self.sector), due[self.sector])
        return Status.RUNNING

    def _choose(self, due, coverage, pose):
        best = max(due.values())
        theta_p = self.bb.get(inputs.PLATFORM_ANGLE)
        camera = pose[2] + (STRAIGHT_ANGLE_RAD if theta_p is None else theta_p)
        near_best = [k for k, v in due.items() if v >= best - SCORE_TIE_M]
        return min(near_best, key=lambda k: (abs(angle_diff(coverage.centre_rad(k), camera)), k))

    def _aim(self, coverage, pose):
        bearing = coverage.centre_rad(self.sector)
        reach = coverage.params.detection_range_m
        point = (pose[0] + reach * math.cos(bearing), pose[1] + reach * math.sin(bearing),
                 self.hardware.hexagon.center_z_m)
        return clamp(aim_angle(point_in_base(pose, point), self.hardware), *self.limits_rad)


def robot_distance(pose, sighting):
    """Distance (m) from this robot's pose to where ``sighting`` put the other robot."""
    if pose is None or sighting.position_map is None:
        return sighting.distance_m
    return math.hypot(sighting.position_map[0] - pose[0], sighting.position_map[1] - pose[1])


class RobotDetected(py_trees.behaviour.Behaviour):
    """Condition "Robot Detected = 1" (``expected=True``) or "= 0": another robot remembered.

    Remembered: seen within ``detection_memory_s`` and not declared lost since.
    """

    def __init__(self, params, expected, namespace=inputs.NAMESPACE):
        super().__init__(name=ROBOT_DETECTED if expected else NO_ROBOT_DETECTED)
        self.expected = expected
        self.memory_s = params.detection_memory_s
        self.bb = inputs.blackboard_client(self.name, read=inputs.INPUT_KEYS + (inputs.LOST,), namespace=namespace)

    def update(self):
        robots = remembered_robots(self.bb, self.memory_s)
        self.feedback_message = "robots remembered: %s" % sorted(robots)
        return Status.SUCCESS if bool(robots) == self.expected else Status.FAILURE
