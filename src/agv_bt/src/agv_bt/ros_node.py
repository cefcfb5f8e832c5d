"""``bt_node``: the perception tree of one robot on ROS (the only module of agv_bt importing rospy).

Subscribes ``ekf/odom`` (pose, its covariance, its twist), ``aruco/devices``, ``platform/joint_states``
(the stamped platform angle, agv_common.platform_joint; relative names, in the robot's namespace) and
``/experiment/start`` (std_msgs/Time, latched: when this robot's virtual leader leaves, for the risk
policy's own plan) and writes them to the tree's blackboard; ticks the tree at ``~tick_rate_hz`` and
publishes ``platform/goal_angle`` (std_msgs/Float32, every tick), ``bt/active``
(std_msgs/String, latched, on change), ``bt/tracked_robot`` (std_msgs/Int32, latched, on change: the robot
the tracking action follows, -1 while none), ``bt/tree`` (std_msgs/String, latched: the tree drawn by
py_trees with each node's status, on change while subscribed) and /diagnostics (diagnostic_updater, ``robotN/bt: tree``:
the active branch, tick and input rates, stale inputs, rejected inputs by reason). Reads
``/scenario`` (landmarks, robot ids, this robot's
initial pose as the pose prior until the EKF speaks), ``robot`` (servo range, camera mount) and
``robot_id``. Never reads ground truth. Bad input is logged (throttled), counted and dropped;
implausible input too (agv_common.plausibility, ``~plausibility`` tolerances): platform angles
outside the servo's joint limits, detection arrays beyond the size limit, detections stamped
outside the stamp window. Sightings are kept at min(stamp, now): they expire by this node's clock.
Live tuning: dynamic_reconfigure servers ``~`` (cfg/Bt.cfg: the phase lengths) and ``~pid``
(cfg/BtPid.cfg: the platform PID gains kp, ki, kd); a change is checked by ``params.retune`` and
swapped into the tree between two ticks (PerceptionTree.retune, state kept), logged at INFO; a refused
one keeps the old values, WARN, answered with them.
"""
import collections
import math
import threading

import diagnostic_updater
import numpy as np

import rospy
from dynamic_reconfigure.server import Server as ReconfigureServer
from agv_msgs.msg import DeviceDetectionArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, Int32, String
from std_msgs.msg import Time as TimeMsg

from agv_common import diagnostics, platform_joint

from agv_bt.inputs import AngleHistory, DeviceSighting
from agv_apf_control.robot_tracker import compose_covariance, largest_sigma_m
from agv_apf_control.virtual_robot import VirtualRobot
from agv_bt.cfg import BtConfig, BtPidConfig
from agv_bt.params import BtParams, retune
from agv_bt.risk import OwnMotion
from agv_bt.tree import PerceptionTree
from agv_common import plausibility
from agv_common.config import ConfigError, pop_frames, robot_from_dict, scenario_from_dict
from agv_common.device import diamond_side_m
from agv_common.transforms import compose2d, pose3_covariance, yaw_from_quaternion

LOG_THROTTLE_S = 5.0     # at most one warning per reason this often
NO_TARGET = -1           # bt/tracked_robot while no robot is followed


class BtNode:
    def __init__(self):
        private = dict(rospy.get_param("~", {}))
        tolerances = plausibility.tolerances_from_dict(private.pop("plausibility", {}))
        self.frames = pop_frames(private, int(rospy.get_param("robot_id")))   # agv_common's keys
        self.device_sources = plausibility.pop_publishers(private, "devices_publishers", rospy.get_namespace())
        if "tick_rate_hz" not in private:
            rospy.logwarn("bt: ~tick_rate_hz not set (config/bt.yaml not loaded?): using the built-in defaults")
        self.params = BtParams.from_dict(private)
        self._source = private      # what self.params came from (retune)
        scenario = scenario_from_dict(rospy.get_param("/scenario"))
        hardware = robot_from_dict(rospy.get_param("robot"))
        self.bounds = plausibility.bounds_from(hardware, scenario, tolerances)
        self.robot_id = int(rospy.get_param("robot_id"))
        self.other_ids = {r.id for r in scenario.robots} - {self.robot_id}
        self.tree = PerceptionTree(self.params, scenario.landmarks.items, hardware, self.robot_id,
                                   [r.id for r in scenario.robots if not r.moving], scenario.arena,
                                   diamond_side_m=diamond_side_m(scenario.landmarks))
        spec = scenario.robot(self.robot_id)
        self.plan = VirtualRobot(spec.trajectory) if spec.moving else None   # this robot's own leader
        self.tree.inputs.set_pose(*spec.initial_pose)   # prior until ekf/odom
        self.pose_cov = None        # (3, 3) of the last ekf/odom, for a sighting's map covariance
        self.history = AngleHistory(self.params.platform_history_s)
        self.angle_hold = plausibility.FutureHold(tolerances)   # angles stamped ahead of this node's clock
        self.lock = threading.Lock()
        self.rejected = collections.Counter()
        self.last_warned = {}
        self.last_active = None
        self.health = diagnostics.NodeHealth(rospy.get_time, {"ekf/odom": 0.5, platform_joint.TOPIC: 0.5})
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID("robot%d" % self.robot_id)
        self.updater.add("tree", self.diagnose)
        rospy.Timer(rospy.Duration(1.0), lambda _e: self.updater.force_update())
        self.goal_pub = rospy.Publisher("platform/goal_angle", Float32, queue_size=1)
        self.active_pub = rospy.Publisher("bt/active", String, queue_size=1, latch=True)
        self.target_pub = rospy.Publisher("bt/tracked_robot", Int32, queue_size=1, latch=True)
        self.last_target = None
        self.snapshot_pub = rospy.Publisher("bt/tree", String, queue_size=1, latch=True)
        self.last_snapshot = None
        rospy.Subscriber("ekf/odom", Odometry, self.on_odom, queue_size=1)
        rospy.Subscriber("aruco/devices", DeviceDetectionArray, self.on_devices, queue_size=5)
        rospy.Subscriber(platform_joint.TOPIC, JointState, self.on_platform_angle, queue_size=5)
        rospy.Subscriber("/experiment/start", TimeMsg, self.on_start, queue_size=1)
        self.reconfigure = (ReconfigureServer(BtConfig, lambda c, _l: self.on_reconfigure(c, None)),
                            ReconfigureServer(BtPidConfig, lambda c, _l: self.on_reconfigure(c, "pid"), "pid"))
        self.timer = rospy.Timer(rospy.Duration(self.params.tick_period_s), self.on_tick)
        rospy.loginfo("bt: robot %d, ticking at %.1f Hz, %d landmarks, other robots %s, target policy %s",
                      self.robot_id, self.params.tick_rate_hz, len(scenario.landmarks.items),
                      sorted(self.other_ids), self.params.target_policy)

    def on_reconfigure(self, config, section):
        """dynamic_reconfigure callback of server ``~`` (section None) or ``~pid``: the tunable values of
        ``config`` checked by ``retune`` and swapped into the tree, or refused with the old values answered."""
        kind = BtConfig if section is None else BtPidConfig
        changes = {key: config[key] for key in kind.defaults}      # = the tunable fields (Bt.cfg, BtPid.cfg)
        old = self.params if section is None else getattr(self.params, section)
        try:
            with self.lock:
                params, source, changed = retune(self.params, self._source, changes, section)
                self.params, self._source = params, source
                self.tree.retune(params)
        except ConfigError as err:
            rospy.logwarn("bt: reconfigure refused, old values kept: %s", err)
            for key in changes:
                config[key] = getattr(old, key)
            return config
        if changed:
            prefix = "" if section is None else section + "."
            rospy.loginfo("bt: reconfigured %s", ", ".join("%s%s %g -> %g" % (prefix, key, a, b)
                                                           for key, (a, b) in sorted(changed.items())))
        return config

    def reject(self, reason, detail=""):
        """Count a dropped input; warn at most every LOG_THROTTLE_S per reason (rospy's throttle is per line)."""
        self.rejected[reason] += 1
        now = rospy.get_time()
        if now - self.last_warned.get(reason, -math.inf) >= LOG_THROTTLE_S or now < self.last_warned[reason]:
            self.last_warned[reason] = now
            rospy.logwarn("bt: rejected %s (%d so far) %s", reason, self.rejected[reason], detail)

    def diagnose(self, stat):
        """diagnostic_updater task: the active branch, rates, stale inputs, rejections (agv_common.diagnostics)."""
        report = self.health.report(dict(self.rejected))
        report.add("active_branch", self.last_active or "none yet")
        if self.rejected.get("tick_error"):
            report.worse(diagnostics.WARN, "%d ticks failed" % self.rejected["tick_error"])
        stat.summary(report.level, report.message)
        for key, value in report.values:
            stat.add(key, value)
        return stat

    def on_odom(self, msg):
        self.health.received("ekf/odom")
        if msg.header.frame_id.lstrip("/") not in (self.frames.map, ""):   # ekf/odom is in map (INTERFACES.md)
            self.reject("odom_frame", "frame_id '%s' is not '%s'" % (msg.header.frame_id, self.frames.map))
            return
        q = msg.pose.pose.orientation
        p = msg.pose.pose.position
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        cov = pose3_covariance(msg.pose.covariance)
        v = msg.twist.twist.linear.x
        with self.lock:
            ok = self.tree.inputs.set_pose(p.x, p.y, yaw)
            if ok and np.all(np.isfinite(cov)):
                self.pose_cov = cov
                self.tree.inputs.set_pose_sigma(largest_sigma_m(cov[:2, :2]))
            motion = self.tree.inputs.own_motion()
            if ok and math.isfinite(v) and motion.start_s is None:      # before the start: the plan from its
                self.tree.inputs.set_own_motion(OwnMotion(                # beginning, else the EKF velocity
                    self.plan, velocity_xy=(v * math.cos(yaw), v * math.sin(yaw))))
        if not ok:
            self.reject("odom_nan", "non-finite pose")

    def on_start(self, msg):
        if msg.data.is_zero() or self.plan is None:
            return
        with self.lock:
            self.tree.inputs.set_own_motion(OwnMotion(self.plan, msg.data.to_sec()))

    def on_platform_angle(self, msg):
        """theta_p at its stamp (the time the servo was read; arrival time when unstamped)."""
        self.health.received(platform_joint.TOPIC)
        angle = platform_joint.angle_from(msg.name, msg.position)
        if isinstance(angle, str):
            self.reject("platform_angle", angle)
            return
        now = rospy.get_time()
        stamp = now if msg.header.stamp.is_zero() else msg.header.stamp.to_sec()
        problem = plausibility.platform_angle_problem(angle, self.bounds)
        with self.lock:
            self.release_angles(now)
            due_now = False
            if problem is None:   # ahead of this node's (lagging) clock: held until it passes (plausibility.FutureHold)
                due_now, problem = self.angle_hold.offer(stamp, now, (stamp, angle))
            if due_now:
                self.history.add(stamp, angle)
                self.tree.inputs.set_platform_angle(angle)
        if problem is not None:
            self.reject("platform_angle_" + problem[0], problem[1])

    def release_angles(self, now_s):
        """Apply the held platform angles the clock has passed (call with the lock held)."""
        for stamp, angle in self.angle_hold.due(now_s):
            self.history.add(stamp, angle)
            self.tree.inputs.set_platform_angle(angle)

    def on_devices(self, msg):
        self.health.received("aruco/devices")
        now = rospy.get_time()
        stamp = msg.header.stamp.to_sec() or now
        problem = (plausibility.source_problem(getattr(msg, "_connection_header", {}).get("callerid"),
                                               self.device_sources)
                   or plausibility.size_problem(len(msg.detections), self.bounds.tolerances.max_array_length,
                                                "detections")
                   or plausibility.stamp_problem(stamp, now, self.bounds.tolerances))
        if problem is not None:   # a stamp 1e5 s ahead made a sighting that never expired (issue 20)
            self.reject("devices_" + problem[0], problem[1])
            return
        stamp = min(stamp, now)
        with self.lock:
            self.release_angles(now)
            theta_p = self.history.at(stamp)
            for d in msg.detections:
                self.add_detection(d, stamp, theta_p)

    def add_detection(self, d, stamp, theta_p):
        if d.robot_id not in self.other_ids:
            self.reject("device_unknown_id", "robot_id %d is not another robot of the scenario" % d.robot_id)
            return
        distance = math.hypot(d.relative.x, d.relative.y)
        pose = self.tree.inputs.pose()
        cov = None
        if pose is not None and self.pose_cov is not None:
            rel_cov = np.asarray(d.covariance, float).reshape(3, 3)[:2, :2]
            cov = compose_covariance(pose, self.pose_cov, (d.relative.x, d.relative.y), rel_cov).tolist()
        sighting = DeviceSighting(d.robot_id, stamp, d.bearing, distance, theta_p,
                                  position_in_map(pose, d.relative), cov)
        if not self.tree.inputs.add_sighting(sighting):
            self.reject("device_nan", "robot %d: non-finite bearing or relative pose" % d.robot_id)

    def on_tick(self, event):
        try:
            with self.lock:
                goal, active = self.tree.tick(rospy.get_time())
                target = self.tree.tracked_robot()
        except Exception as err:  # a node never dies on input: log, count, keep ticking
            self.reject("tick_error", repr(err))
            return
        self.health.sent("tick")
        if goal is not None:
            self.goal_pub.publish(Float32(goal))
            self.health.sent("platform/goal_angle")
        if active and active != self.last_active:
            self.active_pub.publish(String(active))
            self.last_active = active
        target = NO_TARGET if target is None else int(target)
        if target != self.last_target:
            self.target_pub.publish(Int32(target))
            self.last_target = target
        self.publish_snapshot()

    def publish_snapshot(self):
        """``bt/tree``: py_trees' own drawing of the tree with each node's status, on change, only while
        someone listens (``rostopic echo -p bt/tree`` or ``rosrun agv_bt bt_view``)."""
        if self.snapshot_pub.get_num_connections() == 0:
            return
        with self.lock:
            snapshot = self.tree.ascii(show_status=True)
        if snapshot != self.last_snapshot:
            self.snapshot_pub.publish(String(snapshot))
            self.last_snapshot = snapshot


def position_in_map(pose, relative):
    """(x, y) in map of a device seen at ``relative`` (geometry_msgs/Pose2D, base_link), or None without a pose."""
    if pose is None:
        return None
    x, y, _ = compose2d(pose, (relative.x, relative.y, 0.0))
    return (x, y)


def main():
    rospy.init_node("bt")
    try:
        node = BtNode()
    except (ConfigError, KeyError, ValueError) as err:
        rospy.logfatal("bt: bad configuration: %s", err)
        raise SystemExit(1) from err
    rospy.on_shutdown(lambda: rospy.loginfo("bt: rejected inputs: %s", dict(node.rejected)))   # fault tests read it
    rospy.spin()
