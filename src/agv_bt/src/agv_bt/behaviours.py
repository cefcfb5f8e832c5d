"""The leaves of the perception tree (SPEC Sec. 11, paper Fig. 2), no ROS.

Each leaf reads its inputs from the blackboard (``agv_bt.inputs``), never from ROS, and the
actions write the platform goal and their own name there. Time is the blackboard's ``now_s``, so
a fake clock drives them in tests exactly as ROS time does on a robot.
"""
import py_trees
from py_trees.common import Status

from agv_bt import inputs
from agv_bt.aiming import candidate_aims, landmark_aim
from agv_bt.pid import PlatformPid, clamp

LOOK_LANDMARKS = "Look towards Landmarks"
LOOK_CLOSEST_ROBOT = "Look towards Closest Robot"
LOOK_STRAIGHT = "Look straight"
ROBOT_DETECTED = "Robot Detected = 1"
NO_ROBOT_DETECTED = "Robot Detected = 0"
STRAIGHT_ANGLE_RAD = 0.0  # "look straight" is theta_p = 0 by definition (SPEC Secs. 2, 11)
TIME_EPSILON_S = 1e-6     # float tolerance of "held for duration_s" (stamps like 10.1 are not exact)


def fresh_sightings(sightings, now_s, timeout_s):
    """The sightings not older than ``timeout_s`` at ``now_s`` (robot_id -> DeviceSighting)."""
    return {rid: s for rid, s in sightings.items() if now_s - s.stamp_s <= timeout_s}


class _Action(py_trees.behaviour.Behaviour):
    """An action that holds for ``duration_s`` (measured on the blackboard clock) and publishes a goal."""

    def __init__(self, name, duration_s):
        super().__init__(name=name)
        self.duration_s = duration_s
        self.start_s = None
        self.bb = inputs.blackboard_client(name, read=inputs.INPUT_KEYS, write=inputs.OUTPUT_KEYS)

    def initialise(self):
        self.start_s = self.bb.get(inputs.NOW)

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
    """

    def __init__(self, params, landmarks, hardware, limits_rad):
        super().__init__(LOOK_LANDMARKS, params.landmarks_duration_s)
        self.params = params
        self.landmarks = tuple(landmarks)
        self.hardware = hardware
        self.limits_rad = limits_rad
        self.landmark_id = None

    def initialise(self):
        super().initialise()
        self.landmark_id = None

    def update(self):
        pose = self.bb.get(inputs.POSE)
        if pose is None or not self.landmarks:
            theta_now = self.bb.get(inputs.PLATFORM_ANGLE)
            self.publish(STRAIGHT_ANGLE_RAD if theta_now is None else theta_now)
            self.feedback_message = "no pose or no landmark: holding the platform"
        else:
            self.publish(self._goal(pose))
        return Status.SUCCESS if self.done() else Status.RUNNING

    def _goal(self, pose):
        p = self.params
        aims = candidate_aims(pose, self.landmarks, self.hardware, self.limits_rad,
                              p.landmark_max_distance_m, p.landmark_max_view_angle_rad)
        if aims:
            kept = [a for a in aims if a.landmark_id == self.landmark_id]
            aim = kept[0] if kept else aims[0]
            self.landmark_id = aim.landmark_id
            self.feedback_message = "landmark %d at theta_p %.3f rad" % (aim.landmark_id, aim.theta_p_rad)
            return aim.theta_p_rad
        nearest = min((landmark_aim(pose, lm, self.hardware) for lm in self.landmarks), key=lambda a: a.distance_m)
        self.landmark_id = None
        self.feedback_message = "no landmark in view: nearest (%d) clamped" % nearest.landmark_id
        return clamp(nearest.theta_p_rad, *self.limits_rad)


class LookStraight(_Action):
    """theta_p = 0 for ``straight_duration_s``."""

    def __init__(self, params):
        super().__init__(LOOK_STRAIGHT, params.straight_duration_s)

    def update(self):
        self.publish(STRAIGHT_ANGLE_RAD)
        self.feedback_message = "looking straight"
        return Status.SUCCESS if self.done() else Status.RUNNING


class LookTowardsClosestRobot(_Action):
    """PID (SPEC Sec. 8) on the bearing of the nearest robot seen; FAILURE once it is lost.

    The target is the closest fresh sighting when the action starts; it stays the target until
    SUCCESS (``track_duration_s``) or FAILURE (not seen for ``robot_lost_timeout_s``).
    """

    def __init__(self, params, limits_rad):
        super().__init__(LOOK_CLOSEST_ROBOT, params.track_duration_s)
        self.timeout_s = params.robot_lost_timeout_s
        self.pid = PlatformPid(params.pid, *limits_rad)
        self.target_id = None

    def initialise(self):
        super().initialise()
        self.pid.reset()
        fresh = fresh_sightings(self.bb.get(inputs.SIGHTINGS), self.bb.get(inputs.NOW), self.timeout_s)
        self.target_id = min(fresh.values(), key=lambda s: s.distance_m).robot_id if fresh else None

    def update(self):
        sighting = self.bb.get(inputs.SIGHTINGS).get(self.target_id)
        if sighting is None or self.bb.get(inputs.NOW) - sighting.stamp_s > self.timeout_s:
            self.feedback_message = "robot %s lost" % self.target_id
            return Status.FAILURE
        theta_p = sighting.theta_p_rad
        if theta_p is None:
            theta_p = self.bb.get(inputs.PLATFORM_ANGLE)
        theta_p = STRAIGHT_ANGLE_RAD if theta_p is None else theta_p
        self.publish(self.pid.update(sighting.bearing_rad, theta_p, sighting.stamp_s))
        self.feedback_message = "tracking robot %d, bearing %.3f rad" % (self.target_id, sighting.bearing_rad)
        return Status.SUCCESS if self.done() else Status.RUNNING

    def terminate(self, new_status):
        self.pid.reset()


class RobotDetected(py_trees.behaviour.Behaviour):
    """Condition "Robot Detected = 1" (``expected=True``) or "= 0": another robot seen recently."""

    def __init__(self, params, expected):
        super().__init__(name=ROBOT_DETECTED if expected else NO_ROBOT_DETECTED)
        self.expected = expected
        self.timeout_s = params.robot_lost_timeout_s
        self.bb = inputs.blackboard_client(self.name, read=inputs.INPUT_KEYS)

    def update(self):
        fresh = fresh_sightings(self.bb.get(inputs.SIGHTINGS), self.bb.get(inputs.NOW), self.timeout_s)
        self.feedback_message = "robots seen: %s" % sorted(fresh)
        return Status.SUCCESS if bool(fresh) == self.expected else Status.FAILURE
