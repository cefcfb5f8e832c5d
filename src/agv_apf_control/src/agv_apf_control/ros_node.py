"""ROS side of agv_apf_control: ``control_node`` (the only module importing rospy and messages).

One node per moving robot, in its namespace ``/robotN``:
- subscribes ``ekf/odom`` (nav_msgs/Odometry, map), ``/experiment/start`` (std_msgs/Time, latched;
  the common start signal), ``/experiment/stop`` (std_msgs/Time, latched: zero cmd_vel from then on,
  held until the node restarts), and by ``~perception``: paper -> ``aruco/devices``
  (agv_msgs/DeviceDetectionArray) only, NO other robot's topic at all; network -> ``/robotM/ekf/odom``
  of every other scenario robot M (the one documented exception to relative names); both -> both;
- tracks every other robot with ``robot_tracker`` (camera detections composed with this robot's
  EKF pose, covariances of both) and avoids their predicted positions, r and R grown by their
  position uncertainty;
- publishes ``cmd_vel`` (geometry_msgs/Twist), ``virtual_robot/pose`` (geometry_msgs/PoseStamped,
  map) and ``control/state`` (agv_msgs/ControlState) at ``~rate_hz``, and /diagnostics
  (diagnostic_updater, ``robotN/control: tracking``: rates, stale ekf/odom, rejected inputs by
  reason, the tracked robots, whether it drives or holds and why).
Live tuning: a dynamic_reconfigure server (cfg/Control.cfg, ``~set_parameters``) for the fields of
ControlParams declared tunable (gains k1-k3, r_m, R_m and the APF's); a change is validated with
``params.retune`` (the start-up checks) and swapped in between two control steps, logged at INFO; a
refused one (e.g. R_m <= r_m) keeps the old values, is logged at WARN and answered with them.
Safety: no, stale (> ``~odom_timeout_s``) or non-finite ``ekf/odom`` -> zero cmd_vel and a
throttled warning; zero cmd_vel on shutdown. Bad input is counted and logged, never raised.
Plausibility (agv_common.plausibility, ``~plausibility`` tolerances): odometry and detections stamped
beyond the future tolerance, detections older than the age limit and detection arrays beyond the size
limit are rejected; obstacle reports are kept at min(stamp, now), so they expire by this node's clock.
"""
import math
import sys
import threading
import time
from collections import Counter

import diagnostic_updater
import numpy as np
import rospy
from geometry_msgs.msg import Pose2D, PoseStamped, Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Time as TimeMsg
from visualization_msgs.msg import Marker, MarkerArray

from dynamic_reconfigure.server import Server as ReconfigureServer

from agv_apf_control.cfg import ControlConfig
from agv_apf_control.controller import Controller
from agv_apf_control.obstacles import CHANNELS, static_obstacles, tracked_obstacles
from agv_apf_control.params import ParamError, params_from_dict, retune
from agv_apf_control.robot_tracker import RobotTracker, compose_covariance, tracker_params
from agv_apf_control.virtual_robot import VirtualRobot
from agv_common import config, diagnostics, plausibility
from agv_common.transforms import covariance_ellipse, pose3_covariance, quaternion_from_yaw, yaw_from_quaternion
from agv_msgs.msg import ControlState, DeviceDetectionArray

START_TOPIC = "/experiment/start"
STOP_TOPIC = "/experiment/stop"
#: Wall time given to the publisher thread to send the last zero command before the topics close, s.
_SHUTDOWN_FLUSH_S = 0.1


def _param(name):
    if not rospy.has_param(name):
        raise config.ConfigError("missing parameter '%s'" % rospy.resolve_name(name))
    return rospy.get_param(name)


def pose_from_odometry(msg, map_frame="map"):
    """(x_m, y_m, theta_rad) of an ekf/odom message in ``map_frame``, or a string saying why it is unusable."""
    if msg.header.frame_id not in ("", map_frame):
        return "frame '%s' is not '%s'" % (msg.header.frame_id, map_frame)
    if msg.header.stamp.is_zero():
        return "zero stamp"
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    values = (p.x, p.y, q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        return "non-finite pose"
    if q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12:
        return "zero quaternion"
    return (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))


TRACKED_COLOUR = {True: (0.5, 0.5, 0.5), False: (1.0, 0.5, 0.0)}   # static grey, moving orange (r, g, b)


def tracked_markers(estimates, stamp, frame_id, n_sigma):
    """visualization_msgs/MarkerArray of the tracked robots: per robot a flat ellipse of its
    ``n_sigma`` position uncertainty (agv_common.transforms.covariance_ellipse) and a label
    "robot M (age s)"; a DELETEALL first clears robots no longer tracked."""
    markers = [Marker(action=Marker.DELETEALL, ns="tracked_robots")]
    for robot_id, est in sorted(estimates.items()):
        major_m, minor_m, angle_rad = covariance_ellipse(est.covariance_xy, n_sigma)
        qx, qy, qz, qw = quaternion_from_yaw(angle_rad)
        r, g, b = TRACKED_COLOUR[est.static]
        ellipse = Marker(type=Marker.CYLINDER, action=Marker.ADD, ns="tracked_robots", id=2 * robot_id)
        ellipse.pose.position.x, ellipse.pose.position.y = est.x_m, est.y_m
        ellipse.pose.orientation.x, ellipse.pose.orientation.y = qx, qy
        ellipse.pose.orientation.z, ellipse.pose.orientation.w = qz, qw
        ellipse.scale.x, ellipse.scale.y, ellipse.scale.z = max(major_m, 0.01), max(minor_m, 0.01), 0.01
        ellipse.color.r, ellipse.color.g, ellipse.color.b, ellipse.color.a = r, g, b, 0.4
        label = Marker(type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, ns="tracked_robots", id=2 * robot_id + 1,
                       text="robot %d (%.1f s)" % (robot_id, est.age_s))
        label.pose.position.x, label.pose.position.y, label.pose.position.z = est.x_m, est.y_m, 0.3
        label.pose.orientation.w = 1.0
        label.scale.z = 0.1
        label.color.r, label.color.g, label.color.b, label.color.a = r, g, b, 1.0
        markers.extend([ellipse, label])
    for marker in markers:
        marker.header.stamp, marker.header.frame_id = stamp, frame_id
    return MarkerArray(markers=markers)


class ControlNode:
    """Virtual-leader tracking with APF avoidance for robot ``robot_id`` (SPEC Secs. 9-10)."""

    def __init__(self):
        self.robot_id = int(_param("robot_id"))
        scenario = config.scenario_from_dict(_param("/scenario"))
        hardware = config.robot_from_dict(_param("robot"))
        private = dict(rospy.get_param("~", {}))
        self.tolerances = plausibility.tolerances_from_dict(private.pop("plausibility", {}))
        self.frames = config.pop_frames(private, self.robot_id)     # agv_common's keys
        self.device_sources = plausibility.pop_publishers(private, "devices_publishers", rospy.get_namespace())
        self.params = params_from_dict(private, hardware)
        self._source, self._hardware = private, hardware     # what self.params came from (retune)
        self._step_lock = threading.Lock()                   # a control step sees one set of params
        spec = scenario.robot(self.robot_id)
        if not spec.moving:
            raise config.ConfigError("robot %d is static in scenario '%s': it needs no control node"
                                     % (spec.id, scenario.name))
        self.controller = Controller(self.params, VirtualRobot(spec.trajectory),
                                     static_obstacles(scenario.static_obstacles),
                                     [r.id for r in scenario.robots if not r.moving], scenario.arena)
        self.tracker = RobotTracker(self.robot_id, [r.id for r in scenario.robots],
                                    [r.id for r in scenario.robots if not r.moving],   # never grow (cannot move)
                                    tracker_params(self.params))
        self.rejected = Counter()
        self._last_warning = {}     # what -> monotonic time of its last warning
        self.odom = None            # (pose, rospy.Time, pose covariance (3, 3) of x, y, theta)
        self.start = None           # rospy.Time of the start signal
        self.stopped = False        # /experiment/stop received: zero cmd_vel for good
        self.holding = None         # why cmd_vel is held at zero (None: it is not), for the diagnostics
        self.health = diagnostics.NodeHealth(rospy.get_time, {"ekf/odom": self.params.odom_timeout_s})
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID(config.robot_name(self.robot_id))
        self.updater.add("tracking", self.diagnose)
        rospy.Timer(rospy.Duration(1.0), lambda _e: self.updater.force_update())
        self._connect([r.id for r in scenario.robots if r.id != self.robot_id])
        self.reconfigure = ReconfigureServer(ControlConfig, self.on_reconfigure)
        self.timer = rospy.Timer(rospy.Duration.from_sec(1.0 / self.params.rate_hz), self.on_timer)
        rospy.on_shutdown(self.stop)
        rospy.loginfo("control: robot %d, perception %s, %d static obstacles, leader lasts %.1f s",
                      self.robot_id, self.params.perception, len(scenario.static_obstacles),
                      self.controller.virtual_robot.duration_s)

    def _connect(self, other_ids):
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.virtual_pub = rospy.Publisher("virtual_robot/pose", PoseStamped, queue_size=1)
        self.state_pub = rospy.Publisher("control/state", ControlState, queue_size=1)
        self.tracked_pub = rospy.Publisher("control/tracked_robots", MarkerArray, queue_size=1)
        rospy.Subscriber("ekf/odom", Odometry, self.on_odom, queue_size=1)
        rospy.Subscriber(START_TOPIC, TimeMsg, self.on_start, queue_size=1)
        rospy.Subscriber(STOP_TOPIC, TimeMsg, self.on_stop, queue_size=1)
        channels = CHANNELS[self.params.perception]
        if "vision" in channels:
            rospy.Subscriber("aruco/devices", DeviceDetectionArray, self.on_devices, queue_size=5)
        if "network" in channels:       # never in paper mode: the rostest checks the node's subscriptions
            for other in other_ids:     # absolute names: the one documented exception (README)
                topic = "/%s/ekf/odom" % config.robot_name(other)
                rospy.Subscriber(topic, Odometry, self.on_network_odom, callback_args=other, queue_size=1)

    # ------------------------------------------------------------------ input
    def warn(self, what, text, *args):
        """A warning throttled per kind ``what`` (rospy's throttle is per call site, which would let one
        kind of bad input hide another)."""
        now = time.monotonic()
        if now - self._last_warning.get(what, -math.inf) >= self.params.log_throttle_s:
            self._last_warning[what] = now
            rospy.logwarn("control: " + text, *args)

    def reject(self, what, reason):
        self.rejected[what] += 1
        self.warn(what, "rejected %s (%s); %d rejected so far", what, reason, self.rejected[what])

    def diagnose(self, stat):
        """diagnostic_updater task: rates, stale inputs, rejections (agv_common.diagnostics), the state."""
        report = self.health.report(dict(self.rejected))
        now_s = rospy.get_time()
        report.add("tracked_robots", " ".join(str(i) for i in self.tracker.estimates(now_s)) or "none")
        report.add("perception", self.params.perception)
        report.add("state", "driving" if self.holding is None else "holding: " + self.holding)
        if self.holding is not None and self.start is not None and not self.stopped:
            report.worse(diagnostics.WARN, "zero cmd_vel: " + self.holding)
        stat.summary(report.level, report.message)
        for key, value in report.values:
            stat.add(key, value)
        return stat

    def on_reconfigure(self, config, _level):
        """dynamic_reconfigure callback: the tunable values of ``config`` checked by ``retune`` and swapped
        in whole, or refused with the old values answered."""
        changes = {key: config[key] for key in ControlConfig.defaults}   # = the tunable fields (Control.cfg)
        try:
            params, source, changed = retune(self._source, changes, self._hardware)
        except ParamError as err:
            rospy.logwarn("control: reconfigure refused, old values kept: %s", err)
            for key in changes:
                config[key] = self._source[key]
            return config
        if changed:
            with self._step_lock:
                self.params = self.controller.params = params
                self._source = source
            rospy.loginfo("control: reconfigured %s", ", ".join("%s %g -> %g" % (key, old, new)
                                                                for key, (old, new) in sorted(changed.items())))
        return config

    def on_odom(self, msg):
        self.health.received("ekf/odom")
        pose = pose_from_odometry(msg, self.frames.map)
        if isinstance(pose, str):
            self.odom = None        # a broken estimate must stop the robot, not leave the last good one
            self.reject("ekf/odom", pose)
            return
        now = rospy.Time.now()
        ahead_s = (msg.header.stamp - now).to_sec()
        if ahead_s > self.tolerances.future_hold_s:   # it would not time out: the robot would drive on it
            self.odom = None
            self.reject("ekf/odom/" + plausibility.STAMP_FUTURE, "stamped %.3f s ahead of the clock" % ahead_s)
            return
        # up to future_hold_s ahead (this node's /clock lags the EKF's under load): used, and aged by this
        # node's clock from now on, min(stamp, now), so it times out like any other (memories rule)
        self.odom = (pose, min(msg.header.stamp, now), pose3_covariance(msg.pose.covariance))

    def on_network_odom(self, msg, robot_id):
        self.health.received("/robot%d/ekf/odom" % robot_id)
        pose = pose_from_odometry(msg, self.frames.map)
        if isinstance(pose, str):
            self.reject("/robot%d/ekf/odom" % robot_id, pose)
            return
        stamp_s = self.memory_stamp(msg.header.stamp.to_sec(), "/robot%d/ekf/odom" % robot_id)
        if stamp_s is None:
            return
        cov = pose3_covariance(msg.pose.covariance)[:2, :2]
        reason = self.tracker.update(robot_id, pose[0], pose[1], cov, stamp_s)
        if reason is not None:
            self.reject("/robot%d/ekf/odom" % robot_id, reason)

    def memory_stamp(self, stamp_s, what):
        """The stamp (s) an obstacle report is kept at, min(stamp, now): memories expire by this node's
        clock, never by the message's (issue 20: a detection stamped 1e5 s ahead never expired); None
        (rejected) outside the stamp window."""
        now_s = rospy.get_time()
        problem = plausibility.stamp_problem(stamp_s, now_s, self.tolerances)
        if problem is not None:
            self.reject("%s/%s" % (what, problem[0]), problem[1])   # counted by topic and reason
            return None
        return min(stamp_s, now_s)

    def on_devices(self, msg):
        self.health.received("aruco/devices")
        problem = (plausibility.source_problem(getattr(msg, "_connection_header", {}).get("callerid"),
                                               self.device_sources)
                   or plausibility.size_problem(len(msg.detections), self.tolerances.max_array_length, "detections"))
        if problem is not None:
            self.reject("aruco/devices/" + problem[0], problem[1])
            return
        stamp_s = self.memory_stamp(msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else rospy.get_time(),
                                    "aruco/devices")
        if stamp_s is None:
            return
        if self.odom is None:
            self.reject("aruco/devices detection", "no own EKF pose for its covariance")
            return
        own_pose, _, own_cov = self.odom
        for detection in msg.detections:
            where, rel = detection.global_, detection.relative
            rel_cov = np.asarray(detection.covariance, float).reshape(3, 3)[:2, :2]
            cov = compose_covariance(own_pose, own_cov, (rel.x, rel.y), rel_cov)
            reason = self.tracker.update(detection.robot_id, where.x, where.y, cov, stamp_s)
            if reason is not None:
                self.reject("aruco/devices detection", reason)

    def on_start(self, msg):
        if msg.data.is_zero():
            self.reject(START_TOPIC, "zero time")
            return
        if self.start is None:
            rospy.loginfo("control: start signal, the virtual robot leaves at t=%.2f s", msg.data.to_sec())
        elif msg.data != self.start:     # a second experiment node, or garbage: say so, but not per message
            self.warn(START_TOPIC, "start signal moved from t=%.2f s to t=%.2f s", self.start.to_sec(),
                      msg.data.to_sec())
        self.start = msg.data

    def on_stop(self, _msg):
        if not self.stopped:
            rospy.logwarn("control: %s received -> zero cmd_vel, held until this node restarts", STOP_TOPIC)
        self.stopped = True

    # ------------------------------------------------------------------ output
    def odom_problem(self, now):
        if self.odom is None:
            return "no valid ekf/odom"
        age = (now - self.odom[1]).to_sec()
        if age > self.params.odom_timeout_s:
            return "ekf/odom is %.2f s old (timeout %.2f s)" % (age, self.params.odom_timeout_s)
        return None

    def on_timer(self, event):
        """Control period. An unexpected error stops the robot and is logged; it never kills the timer
        thread (rospy would not restart it and the robot would keep its last command)."""
        try:
            with self._step_lock:
                self.control_step()
        except Exception as err:  # noqa: BLE001 - the last line of defence of a moving robot
            self.publish_cmd(0.0, 0.0)
            self.reject("control step", "%s: %s" % (type(err).__name__, err))

    def control_step(self):
        if self.stopped:
            self.holding = "stopped (%s)" % STOP_TOPIC
            self.publish_cmd(0.0, 0.0)
            return
        now = rospy.Time.now()
        t_s = (now - self.start).to_sec() if self.start is not None else None
        if t_s is not None and t_s < 0.0:
            t_s = None
        problem = self.odom_problem(now)
        self.holding = problem
        if problem is not None:
            self.publish_cmd(0.0, 0.0)
            self.publish_virtual(now, self.controller.virtual_robot.reference(t_s))
            self.warn("odom", "%s -> zero cmd_vel", problem)
            return
        pose = self.odom[0]
        estimates = self.tracker.estimates(now.to_sec())
        obstacles = tracked_obstacles(estimates, self.params.r_m, self.params.R_m)
        out = self.controller.step(pose, t_s, obstacles)
        self.publish_cmd(out.v_m_s, out.omega_rad_s)
        self.publish_virtual(now, out.reference)
        self.publish_state(now, pose, out)
        if self.tracked_pub.get_num_connections() > 0:
            self.tracked_pub.publish(tracked_markers(estimates, now, self.frames.map, self.params.tracker_n_sigma))

    def publish_cmd(self, v_m_s, omega_rad_s):
        msg = Twist()
        msg.linear.x = v_m_s
        msg.angular.z = omega_rad_s
        self.cmd_pub.publish(msg)
        self.health.sent("cmd_vel")

    def publish_virtual(self, now, reference):
        msg = PoseStamped()
        msg.header.stamp = now
        msg.header.frame_id = self.frames.map
        msg.pose.position.x, msg.pose.position.y = reference.x_m, reference.y_m
        qx, qy, qz, qw = quaternion_from_yaw(reference.theta_rad)
        msg.pose.orientation.x, msg.pose.orientation.y = qx, qy
        msg.pose.orientation.z, msg.pose.orientation.w = qz, qw
        self.virtual_pub.publish(msg)

    def publish_state(self, now, pose, out):
        msg = ControlState()
        msg.header.stamp = now
        msg.header.frame_id = self.frames.map
        msg.virtual_pose = Pose2D(*out.reference.pose)
        msg.estimate = Pose2D(*pose)
        msg.e_x, msg.e_y, msg.e_theta = out.error.e_x_m, out.error.e_y_m, out.error.e_theta_rad
        msg.apf_x, msg.apf_y = out.apf_gradient
        msg.v, msg.omega = out.v_m_s, out.omega_rad_s
        msg.active_obstacles = list(out.active_obstacles)
        self.state_pub.publish(msg)

    def stop(self):
        """Shutdown hook: stop the timer and command zero velocity."""
        self.timer.shutdown()
        self.publish_cmd(0.0, 0.0)
        time.sleep(_SHUTDOWN_FLUSH_S)
        if self.rejected:
            rospy.loginfo("control: rejected inputs: %s", dict(self.rejected))


def main():
    rospy.init_node("control")
    try:
        ControlNode()
    except (config.ConfigError, ParamError, ValueError) as err:
        rospy.logfatal("control: %s", err)
        sys.exit(1)
    rospy.spin()
