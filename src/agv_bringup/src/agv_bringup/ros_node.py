"""The ROS side of agv_bringup (what runs on a robot, and the operator's start/stop tools): the only
module of the package importing rospy and messages.

Small nodes, one ``main(kind)``:
- ``start`` (``rosrun agv_bringup start``): waits until every scenario robot's ``ekf/odom`` is
  alive and localized (agv_bringup.readiness), then publishes ``/experiment/start`` (latched).
- ``stop`` (``rosrun agv_bringup stop``): publishes ``/experiment/stop`` (std_msgs/Time, latched);
  every control node then commands zero and holds.
- ``watchdog``: a real robot's driver topics; an error naming each one silent after ``~timeout_s``.
- ``base_adapter``: a lab base driver's JointState or Odometry -> ``wheel_ticks`` (agv_bringup.base_adapter).
The lab PC's experiment and markers nodes are agv_lab's (agv_lab.ros_node); they share ``make_updater``,
``fill_status``, ``required_param``, ``private_params`` and ``run_node`` from here.

Every node reports on /diagnostics through diagnostic_updater
(agv_common.diagnostics, every ``DIAGNOSTICS_PERIOD_S``): ``start_tool: readiness`` (WARN with who is not
ready while it waits, OK once the start is out), ``robotN/driver_watchdog: watchdog`` (each driver topic's
rate and age; ERROR naming every topic silent for ``timeout_s``), ``robotN/base_adapter: base`` (input
and ``wheel_ticks`` rates, rejections by reason; WARN when the base input is silent for ``max_gap_s``).
"""
import collections
import math
import sys
import time

import diagnostic_updater
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Time as TimeMsg

from agv_common import config, diagnostics

from agv_bringup import base_adapter, params, readiness

from agv_msgs.msg import WheelTicks


DIAGNOSTICS_PERIOD_S = 1.0    # /diagnostics of the start tool, the watchdog and the base adapter, s


def make_updater(hardware_id):
    """A diagnostic_updater forced every DIAGNOSTICS_PERIOD_S (the pattern of every node); add its task."""
    updater = diagnostic_updater.Updater()
    updater.setHardwareID(hardware_id)
    rospy.Timer(rospy.Duration.from_sec(DIAGNOSTICS_PERIOD_S), lambda _e: updater.force_update())
    return updater


def fill_status(stat, report):
    stat.summary(report.level, report.message)
    for key, value in report.values:
        stat.add(key, value)
    return stat


def required_param(name, where):
    if not rospy.has_param(name):
        raise config.ConfigError("missing parameter '%s' (%s)" % (rospy.resolve_name(name), where))
    return rospy.get_param(name)


def private_params(where):
    """All private params of this node as a dict (the node's YAML was loaded into ~)."""
    value = rospy.get_param("~", {})
    if not isinstance(value, dict):
        raise config.ConfigError("private parameters of %s are not a dict" % where)
    return value

# ----------------------------------------------------------------------------- start / stop tools

START_TOPIC = "/experiment/start"
STOP_TOPIC = "/experiment/stop"


class StartTool:
    """``rosrun agv_bringup start``: the start signal of a real run, once the whole team is localized."""

    def __init__(self):
        p = params.read_params(params.StartParams, private_params("start_tool"))
        self.params = readiness.ReadinessParams(p.max_age_s, p.max_position_std_m, p.max_yaw_std_rad)
        self.lead_s, self.timeout_s, self.status_period_s = p.lead_s, p.timeout_s, p.status_period_s
        self.scenario = config.scenario_from_dict(required_param("/scenario", "scenario YAML (master.launch)"))
        self.robot_ids = [r.id for r in self.scenario.robots]
        self.latest = {}                  # robot id -> (stamp_s, (sigma_x, sigma_y, sigma_yaw))
        self.problems = None              # robot id -> why not ready (None: not checked yet, {}: started)
        self.started_for = None           # the start time published, s
        self.health = diagnostics.NodeHealth(rospy.get_time, {self._topic(rid): self.params.max_age_s
                                                              for rid in self.robot_ids})
        self.pub = rospy.Publisher(START_TOPIC, TimeMsg, queue_size=1, latch=True)
        self.subs = [rospy.Subscriber(self._topic(rid), Odometry, self.on_odom, rid,
                                      queue_size=1) for rid in self.robot_ids]
        self.updater = make_updater("lab")
        self.updater.add("readiness", self.diagnose)

    @staticmethod
    def _topic(rid):
        return "/%s/ekf/odom" % config.robot_name(rid)

    def on_odom(self, msg, rid):
        self.health.received(self._topic(rid))
        self.latest[rid] = (msg.header.stamp.to_sec(), readiness.pose_std(msg.pose.covariance))

    def diagnose(self, stat):
        """diagnostic_updater task: WARN naming who is not ready while waiting, OK once the start is out."""
        report = self.health.report()
        report.add("robots", " ".join(config.robot_name(r) for r in self.robot_ids))
        if self.started_for is not None:    # OK, or WARN when a robot's ekf/odom went stale since
            done = "start published for t=%.2f s" % self.started_for
            report.message = done if report.level == diagnostics.OK else done + "; " + report.message
            report.add("start_time_s", self.started_for)
        else:
            problems = self.problems or {}
            for rid in self.robot_ids:
                report.add(config.robot_name(rid), problems.get(rid, "ready") if self.problems is not None
                           else "not checked yet")
            report.worse(diagnostics.WARN, "waiting: " + ("; ".join(
                "%s %s" % (config.robot_name(r), why) for r, why in sorted(problems.items())) or "not checked yet"))
        return fill_status(stat, report)

    def run(self):
        rospy.loginfo("start: waiting until robots %s of scenario %s are alive and localized", self.robot_ids,
                      self.scenario.name)
        wall0, last_status = time.monotonic(), -math.inf
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            problems = readiness.team_problems(self.latest, self.robot_ids, now.to_sec(), self.params)
            self.problems = problems
            if not problems:
                start = now + rospy.Duration.from_sec(self.lead_s)
                self.pub.publish(TimeMsg(data=start))
                self.started_for = start.to_sec()
                self.updater.force_update()
                rospy.loginfo("start: every robot localized; /experiment/start published for t=%.2f s (latched; "
                              "keep this tool running, Ctrl-C ends it)", start.to_sec())
                rospy.spin()
                return
            if time.monotonic() - last_status >= self.status_period_s:
                last_status = time.monotonic()
                rospy.loginfo("start: not ready: %s", "; ".join("%s %s" % (config.robot_name(r), why)
                                                               for r, why in sorted(problems.items())))
            if self.timeout_s > 0.0 and time.monotonic() - wall0 > self.timeout_s:
                raise RuntimeError("team not ready within %.0f s: %s" % (self.timeout_s, problems))
            time.sleep(0.05)


class StopTool:
    """``rosrun agv_bringup stop``: the latched stop; every control node commands zero and holds."""

    def __init__(self):
        self.pub = rospy.Publisher(STOP_TOPIC, TimeMsg, queue_size=1, latch=True)
        self.rejected = 0

    def run(self):
        now = rospy.Time.now()
        self.pub.publish(TimeMsg(data=now))
        rospy.logwarn("stop: /experiment/stop published at t=%.2f s (latched; keep this tool running so that a "
                      "restarted controller sees it too)", now.to_sec())
        rospy.spin()


# ----------------------------------------------------------------------------- driver watchdog

class WatchdogNode:
    """A real robot's driver topics: an error naming each topic that stays silent after ``~timeout_s``
    (and again every ``~repeat_s`` while it stays silent); info when it comes (back)."""

    def __init__(self):
        p = params.read_params(params.WatchdogParams, private_params("driver_watchdog"))
        self.timeout_s, self.repeat_s, topics = p.timeout_s, p.repeat_s, p.topics
        self.last = {rospy.resolve_name(t): None for t in topics}     # topic -> wall time of its last message
        self.names = dict(zip(self.last, topics))                    # resolved -> as configured (relative)
        self.reported = {t: None for t in self.last}
        self.t0 = time.monotonic()
        self.rejected = 0
        self.health = diagnostics.NodeHealth(rospy.get_time, {t: self.timeout_s for t in topics})
        self.subs = [rospy.Subscriber(t, rospy.AnyMsg, self.on_msg, t, queue_size=1) for t in self.last]
        self.timer = rospy.Timer(rospy.Duration.from_sec(0.5), self.on_timer)
        self.updater = make_updater(rospy.get_namespace().strip("/") or "robot")
        self.updater.add("watchdog", self.diagnose)

    def silent(self):
        """{topic as configured: silent s} of the topics silent for timeout_s (wall clock)."""
        now = time.monotonic()
        ages = {self.names[t]: now - (last if last is not None else self.t0) for t, last in self.last.items()}
        return {t: a for t, a in ages.items() if a >= self.timeout_s}

    def diagnose(self, stat):
        """diagnostic_updater task: each driver topic's rate and age; ERROR naming the silent ones."""
        report = self.health.report()
        silent = self.silent()
        if silent:
            report.worse(diagnostics.ERROR, "no message for %.0f s on %s: is its driver running?" % (
                self.timeout_s, ", ".join(sorted(silent))))
        return fill_status(stat, report)

    def on_msg(self, _msg, topic):
        self.health.received(self.names[topic])
        if self.reported[topic] is not None:
            rospy.loginfo("watchdog: %s is publishing now", topic)
            self.reported[topic] = None
        self.last[topic] = time.monotonic()

    def on_timer(self, _event):
        now = time.monotonic()
        for topic, last in self.last.items():
            silent_s = now - (last if last is not None else self.t0)
            if silent_s < self.timeout_s:
                continue
            if self.reported[topic] is None or now - self.reported[topic] >= self.repeat_s:
                self.reported[topic] = now
                rospy.logerr("watchdog: no message on %s for %.0f s: is its driver running (docs/DEPLOYMENT.md)?",
                             topic, silent_s)


# ----------------------------------------------------------------------------- base adapter

class BaseAdapterNode:
    """A lab base driver's output -> ``wheel_ticks`` for the EKF (agv_bringup.base_adapter)."""

    def __init__(self):
        p = params.read_params(params.BaseAdapterParams, private_params("base_adapter"))
        hardware = config.robot_from_dict(required_param("robot", "robot.yaml"))
        self.ticks_per_rev = hardware.drive.ticks_per_revolution
        self.throttle_s = p.log_throttle_s
        self.input = p.input
        self.rejected = 0
        self.reasons = collections.Counter()       # rejected inputs by kind, for /diagnostics
        self.pub = rospy.Publisher("wheel_ticks", WheelTicks, queue_size=10)
        self.in_topic = {"joint_state": "base/joint_states", "odometry": "base/odom"}.get(self.input)
        if self.in_topic is not None:
            self.health = diagnostics.NodeHealth(rospy.get_time, {
                self.in_topic: p.max_gap_s})
        if self.input == "joint_state":
            self.joints = (p.left_joint, p.right_joint)
            self.sub = rospy.Subscriber("base/joint_states", JointState, self.on_joint_state, queue_size=10)
        elif self.input == "odometry":
            self.integrator = base_adapter.TwistIntegrator(hardware.drive.wheel_radius_m,
                                                           hardware.drive.wheel_separation_m,
                                                           p.max_gap_s)
            self.sub = rospy.Subscriber("base/odom", Odometry, self.on_odometry, queue_size=10)
        else:
            raise config.ConfigError("base_adapter.input must be joint_state or odometry, got %r" % self.input)
        self.updater = make_updater(rospy.get_namespace().strip("/") or "robot")
        self.updater.add("base", self.diagnose)

    def reject(self, reason, kind):
        self.rejected += 1
        self.reasons["rejected_" + kind] += 1
        rospy.logwarn_throttle(self.throttle_s, "base_adapter: %s; %d rejected so far", reason, self.rejected)

    def diagnose(self, stat):
        """diagnostic_updater task: input and wheel_ticks rates, rejections by kind, stale base input."""
        report = self.health.report(dict(self.reasons))
        report.add("input", self.in_topic)
        return fill_status(stat, report)

    def on_joint_state(self, msg):
        self.health.received(self.in_topic)
        wheels = base_adapter.joint_positions(msg.name, msg.position, *self.joints)
        if isinstance(wheels, str):
            self.reject(wheels, "joint_state")
            return
        self.publish(msg.header.stamp, *wheels)

    def on_odometry(self, msg):
        self.health.received(self.in_topic)
        t = msg.twist.twist
        reason = self.integrator.step(msg.header.stamp.to_sec(), t.linear.x, t.angular.z)
        if reason is not None:
            self.reject(reason, "odometry")
            return
        self.publish(msg.header.stamp, self.integrator.left_rad, self.integrator.right_rad)

    def publish(self, stamp, left_rad, right_rad):
        msg = WheelTicks(left=base_adapter.ticks_from_angle(left_rad, self.ticks_per_rev),
                         right=base_adapter.ticks_from_angle(right_rad, self.ticks_per_rev))
        msg.header.stamp = stamp if not stamp.is_zero() else rospy.Time.now()
        self.pub.publish(msg)
        self.health.sent("wheel_ticks")

# ----------------------------------------------------------------------------- entry point

NODES = {"start": ("start_tool", StartTool), "stop": ("stop_tool", StopTool),
         "watchdog": ("driver_watchdog", WatchdogNode), "base_adapter": ("base_adapter", BaseAdapterNode)}
TOOLS = ("start", "stop")     # run() to the end; the others spin


def run_node(kind, nodes, tools):
    """Init the node ``nodes[kind]`` = (name, class); a tool (``kind in tools``) runs to its end, a node spins.
    A configuration error exits 2, a tool's RuntimeError 1, both logged fatal."""
    name, cls = nodes[kind]
    rospy.init_node(name)
    try:
        node = cls()
    except (config.ConfigError, ValueError) as err:
        rospy.logfatal("%s: %s", name, err)
        sys.exit(2)
    if kind in tools:
        try:
            node.run()
        except RuntimeError as err:
            rospy.logfatal("%s: %s", name, err)
            sys.exit(1)
        return
    rospy.on_shutdown(lambda: rospy.loginfo("%s: rejected inputs: %d", name, node.rejected))   # fault tests read it
    rospy.spin()


def main(kind):
    run_node(kind, NODES, TOOLS)
