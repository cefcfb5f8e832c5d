"""The ROS side of agv_bringup: the only module importing rospy and messages.

Small nodes, one ``main(kind)``:
- ``experiment``: publishes ``/experiment/start`` (std_msgs/Time, latched) at the scenario's
  start_time_s, prints a progress line, and ends a timed run (the node is ``required``).
- ``start`` (``rosrun agv_bringup start``): waits until every scenario robot's ``ekf/odom`` is
  alive and localized (agv_bringup.readiness), then publishes ``/experiment/start`` (latched).
- ``stop`` (``rosrun agv_bringup stop``): publishes ``/experiment/stop`` (std_msgs/Time, latched);
  every control node then commands zero and holds.
- ``watchdog``: a real robot's driver topics; an error naming each one silent after ``~timeout_s``.
- ``base_adapter``: a lab base driver's JointState or Odometry -> ``wheel_ticks`` (agv_bringup.base_adapter).
- ``markers``: ``/viz/markers`` (visualization_msgs/MarkerArray) for rviz: APF activation
  circles, EKF / ground-truth / virtual paths, virtual robots, detected devices.

Every node reports on /diagnostics through diagnostic_updater
(agv_common.diagnostics, every ``DIAGNOSTICS_PERIOD_S``): ``start_tool: readiness`` (WARN with who is not
ready while it waits, OK once the start is out), ``robotN/driver_watchdog: watchdog`` (each driver topic's
rate and age; ERROR naming every topic silent for ``timeout_s``), ``robotN/base_adapter: base`` (input
and ``wheel_ticks`` rates, rejections by reason; WARN when the base input is silent for ``max_gap_s``),
``experiment: run`` (phase, simulated time, real-time factor), ``markers: markers`` (the
robots' input rates, ``/viz/markers``' rate, rejected inputs by kind).
"""
import collections
import math
import sys
import time

import diagnostic_updater
import rospy
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import ColorRGBA
from std_msgs.msg import Time as TimeMsg
from visualization_msgs.msg import Marker, MarkerArray

from agv_common import config, diagnostics
from agv_common.transforms import quaternion_from_yaw, yaw_from_quaternion

from agv_bringup import base_adapter, launch_gen, progress, readiness, viz

from agv_msgs.msg import DeviceDetectionArray, WheelTicks


DIAGNOSTICS_PERIOD_S = 1.0    # /diagnostics of the start tool, the watchdog and the base adapter, s


def _updater(hardware_id):
    """A diagnostic_updater forced every DIAGNOSTICS_PERIOD_S (the pattern of every node); add its task."""
    updater = diagnostic_updater.Updater()
    updater.setHardwareID(hardware_id)
    rospy.Timer(rospy.Duration.from_sec(DIAGNOSTICS_PERIOD_S), lambda _e: updater.force_update())
    return updater


def _fill(stat, report):
    stat.summary(report.level, report.message)
    for key, value in report.values:
        stat.add(key, value)
    return stat


def _param(name, where):
    if not rospy.has_param(name):
        raise config.ConfigError("missing parameter '%s' (%s)" % (rospy.resolve_name(name), where))
    return rospy.get_param(name)


def _private(where):
    """All private params of this node as a dict (the node's YAML was loaded into ~)."""
    value = rospy.get_param("~", {})
    if not isinstance(value, dict):
        raise config.ConfigError("private parameters of %s are not a dict" % where)
    return value


# ----------------------------------------------------------------------------- experiment

class ExperimentNode:
    """Start signal and timekeeper of a run (DEVELOPING.md, 'Experiment start signal')."""

    def __init__(self):
        p = _private("experiment_node")
        self.scenario = config.scenario_from_dict(_param("/scenario", "scenario YAML"))
        if rospy.has_param("/team/robots"):       # set by a generated team launch (agv_bringup.launch_gen)
            wrong = launch_gen.team_mismatch(self.scenario, rospy.get_param("/team/robots"),
                                             rospy.get_param("/team/moving", []))
            if wrong:
                raise config.ConfigError(wrong)
        duration = config._get(p, "duration_s", "experiment", float)
        self.duration_s = duration if duration > 0.0 else self.scenario.duration_s
        self.shutdown_at_end = bool(config._get(p, "shutdown_at_end", "experiment"))
        self.progress_period_s = config._positive(p, "progress_period_s", "experiment")
        self.clock_timeout_s = config._positive(p, "clock_timeout_s", "experiment")
        self.sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.pub = rospy.Publisher("/experiment/start", TimeMsg, queue_size=1, latch=True)
        self.state = {"phase": "waiting for the clock", "t_s": 0.0, "real_time_factor": 0.0}
        self.updater = _updater("lab")
        self.updater.add("run", self.diagnose)

    def diagnose(self, stat):
        """diagnostic_updater task: the run's phase (waiting for the clock, before the start, running,
        ended), its simulated time since the start of the clock and the real-time factor so far."""
        report = diagnostics.Report(diagnostics.OK, self.state["phase"])
        for key in ("t_s", "real_time_factor"):
            report.add(key, self.state[key])
        report.add("duration_s", self.duration_s)
        return _fill(stat, report)

    def wait_for_clock(self):
        """Block until time is valid (first /clock with use_sim_time); return its value."""
        deadline = time.monotonic() + self.clock_timeout_s
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            if not now.is_zero():
                return now
            if time.monotonic() > deadline:
                raise RuntimeError("no /clock within %.0f s (is the simulator's world node running?)"
                                   % self.clock_timeout_s)
            time.sleep(0.05)
        return rospy.Time.now()

    def run(self):
        t_first = self.wait_for_clock()
        base = rospy.Time(0) if self.sim_time else t_first
        start = base + rospy.Duration.from_sec(self.scenario.start_time_s)
        end = base + rospy.Duration.from_sec(self.duration_s)
        wall0, sim0, last_print, started = time.monotonic(), t_first.to_sec(), 0.0, False
        self.state["phase"] = "before the start"
        rospy.loginfo("experiment %s: start signal at t=%.2f s, end at t=%.2f s", self.scenario.name,
                      start.to_sec(), end.to_sec())
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            self.state.update(t_s=now.to_sec() - base.to_sec(),
                              real_time_factor=progress.real_time_factor(now.to_sec() - sim0, time.monotonic() - wall0))
            if not started and now >= start:
                self.pub.publish(TimeMsg(data=start))
                started = True
                self.state["phase"] = "running"
                self._print(progress.start_line(now.to_sec()))
            if time.monotonic() - last_print >= self.progress_period_s:
                last_print = time.monotonic()
                self._progress(now.to_sec() - base.to_sec(), wall0, sim0, now.to_sec())
            if self.shutdown_at_end and now >= end:
                self.state["phase"] = "ended"
                self._print(progress.done_line(now.to_sec() - sim0, time.monotonic() - wall0))
                rospy.signal_shutdown("experiment finished")
                return
            time.sleep(0.02)

    def _progress(self, t_rel, wall0, sim0, now):
        wall = time.monotonic() - wall0
        self._print(progress.progress_line(t_rel, self.duration_s, wall, progress.real_time_factor(now - sim0, wall)))

    @staticmethod
    def _print(line):
        sys.stdout.write(line + "\n")
        sys.stdout.flush()


# ----------------------------------------------------------------------------- start / stop tools

START_TOPIC = "/experiment/start"
STOP_TOPIC = "/experiment/stop"


class StartTool:
    """``rosrun agv_bringup start``: the start signal of a real run, once the whole team is localized."""

    def __init__(self):
        p = _private("start_tool")
        self.params = readiness.ReadinessParams.from_dict(p, "start")
        self.lead_s = config._get(p, "lead_s", "start", float)
        self.timeout_s = config._get(p, "timeout_s", "start", float)
        self.status_period_s = config._positive(p, "status_period_s", "start")
        self.scenario = config.scenario_from_dict(_param("/scenario", "scenario YAML (master.launch)"))
        self.robot_ids = [r.id for r in self.scenario.robots]
        self.latest = {}                  # robot id -> (stamp_s, (sigma_x, sigma_y, sigma_yaw))
        self.problems = None              # robot id -> why not ready (None: not checked yet, {}: started)
        self.started_for = None           # the start time published, s
        self.health = diagnostics.NodeHealth(rospy.get_time, {self._topic(rid): self.params.max_age_s
                                                              for rid in self.robot_ids})
        self.pub = rospy.Publisher(START_TOPIC, TimeMsg, queue_size=1, latch=True)
        self.subs = [rospy.Subscriber(self._topic(rid), Odometry, self.on_odom, rid,
                                      queue_size=1) for rid in self.robot_ids]
        self.updater = _updater("lab")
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
        return _fill(stat, report)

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
        p = _private("driver_watchdog")
        self.timeout_s = config._positive(p, "timeout_s", "watchdog")
        self.repeat_s = config._positive(p, "repeat_s", "watchdog")
        topics = config._get(p, "topics", "watchdog")
        if not isinstance(topics, list) or not topics or not all(isinstance(t, str) for t in topics):
            raise config.ConfigError("watchdog.topics must be a non-empty list of topic names, got %r" % (topics,))
        self.last = {rospy.resolve_name(t): None for t in topics}     # topic -> wall time of its last message
        self.names = dict(zip(self.last, topics))                    # resolved -> as configured (relative)
        self.reported = {t: None for t in self.last}
        self.t0 = time.monotonic()
        self.rejected = 0
        self.health = diagnostics.NodeHealth(rospy.get_time, {t: self.timeout_s for t in topics})
        self.subs = [rospy.Subscriber(t, rospy.AnyMsg, self.on_msg, t, queue_size=1) for t in self.last]
        self.timer = rospy.Timer(rospy.Duration.from_sec(0.5), self.on_timer)
        self.updater = _updater(rospy.get_namespace().strip("/") or "robot")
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
        return _fill(stat, report)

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
        p = _private("base_adapter")
        hardware = config.robot_from_dict(_param("robot", "robot.yaml"))
        self.ticks_per_rev = hardware.drive.ticks_per_revolution
        self.throttle_s = config._positive(p, "log_throttle_s", "base_adapter")
        self.input = str(config._get(p, "input", "base_adapter"))
        self.rejected = 0
        self.reasons = collections.Counter()       # rejected inputs by kind, for /diagnostics
        self.pub = rospy.Publisher("wheel_ticks", WheelTicks, queue_size=10)
        self.in_topic = {"joint_state": "base/joint_states", "odometry": "base/odom"}.get(self.input)
        if self.in_topic is not None:
            self.health = diagnostics.NodeHealth(rospy.get_time, {
                self.in_topic: config._positive(p, "max_gap_s", "base_adapter")})
        if self.input == "joint_state":
            self.joints = (str(config._get(p, "left_joint", "base_adapter")),
                           str(config._get(p, "right_joint", "base_adapter")))
            self.sub = rospy.Subscriber("base/joint_states", JointState, self.on_joint_state, queue_size=10)
        elif self.input == "odometry":
            self.integrator = base_adapter.TwistIntegrator(hardware.drive.wheel_radius_m,
                                                           hardware.drive.wheel_separation_m,
                                                           config._positive(p, "max_gap_s", "base_adapter"))
            self.sub = rospy.Subscriber("base/odom", Odometry, self.on_odometry, queue_size=10)
        else:
            raise config.ConfigError("base_adapter.input must be joint_state or odometry, got %r" % self.input)
        self.updater = _updater(rospy.get_namespace().strip("/") or "robot")
        self.updater.add("base", self.diagnose)

    def reject(self, reason, kind):
        self.rejected += 1
        self.reasons["rejected_" + kind] += 1
        rospy.logwarn_throttle(self.throttle_s, "base_adapter: %s; %d rejected so far", reason, self.rejected)

    def diagnose(self, stat):
        """diagnostic_updater task: input and wheel_ticks rates, rejections by kind, stale base input."""
        report = self.health.report(dict(self.reasons))
        report.add("input", self.in_topic)
        return _fill(stat, report)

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


# ----------------------------------------------------------------------------- markers

class RobotViz:
    """Latest state of one robot for the markers."""

    def __init__(self, spec, params):
        self.spec = spec
        self.ekf = None               # (x, y, theta)
        self.truth = None
        self.virtual = None
        self.detections = []          # [(stamp_s, x, y, robot_id)]
        self.paths = {k: viz.PathBuffer(params.path_min_step_m, params.path_max_points)
                      for k in ("ekf", "truth", "virtual")}


def _pose_tuple(pose):
    q = pose.orientation
    return (pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))


class MarkersNode:
    """Publishes /viz/markers at a fixed rate from the robots' topics (visual aid only)."""

    def __init__(self):
        self.p = viz.MarkerParams.from_dict(_private("markers_node"))
        self.scenario = config.scenario_from_dict(_param("/scenario", "scenario YAML"))
        self.robots = {spec.id: RobotViz(spec, self.p) for spec in self.scenario.robots}
        self.rejected = 0                          # rejected inputs (the fault tests read the shutdown line)
        self.reasons = collections.Counter()       # ... by kind, for /diagnostics
        self.health = diagnostics.NodeHealth(rospy.get_time)
        self.updater = _updater("lab")
        self.updater.add("markers", self.diagnose)
        self.subs = []
        for rid in self.robots:
            name = config.robot_name(rid)
            self.subs.append(rospy.Subscriber(name + "/ekf/odom", Odometry, self.on_pose, (rid, "ekf"), queue_size=5))
            self.subs.append(rospy.Subscriber("/vrpn_client_node/%s/pose" % name, PoseStamped, self.on_pose,
                                              (rid, "truth"), queue_size=5))
            self.subs.append(rospy.Subscriber(name + "/virtual_robot/pose", PoseStamped, self.on_pose,
                                              (rid, "virtual"), queue_size=5))
            self.subs.append(rospy.Subscriber(name + "/aruco/devices", DeviceDetectionArray, self.on_devices,
                                              rid, queue_size=5))
        self.pub = rospy.Publisher("/viz/markers", MarkerArray, queue_size=1)
        self.timer = rospy.Timer(rospy.Duration.from_sec(1.0 / self.p.rate_hz), self.on_timer)

    def _reject(self, kind, what):
        self.rejected += 1
        self.reasons[kind] += 1
        rospy.logwarn_throttle(self.p.log_throttle_s, "markers: %s rejected; %d rejected so far", what, self.rejected)

    def diagnose(self, stat):
        """diagnostic_updater task: the robots' input rates, /viz/markers' rate, rejected inputs by kind."""
        return _fill(stat, self.health.report(dict(self.reasons)))

    def on_pose(self, msg, args):
        rid, kind = args
        self.health.received("%s/%s" % (config.robot_name(rid), kind))
        pose = msg.pose.pose if kind == "ekf" else msg.pose
        value = _pose_tuple(pose)
        if not all(math.isfinite(v) for v in value):
            self._reject("non_finite_pose", "non-finite %s pose of robot %d" % (kind, rid))
            return
        setattr(self.robots[rid], kind, value)
        self.robots[rid].paths[kind].add(value[0], value[1])

    def on_devices(self, msg, rid):
        self.health.received("%s/devices" % config.robot_name(rid))
        now = msg.header.stamp.to_sec()
        robot = self.robots[rid]
        robot.detections = [d for d in robot.detections if now - d[0] < self.p.detection_lifetime_s]
        for det in msg.detections:
            g = det.global_       # genpy's name of the field 'global'
            if not (math.isfinite(g.x) and math.isfinite(g.y)):
                self._reject("non_finite_detection", "non-finite detection by robot %d" % rid)
                continue
            robot.detections.append((now, g.x, g.y, det.robot_id))

    def apf_radii(self):
        """(r, R) from the first moving robot's control parameters, or None when not (yet) set."""
        for spec in self.scenario.robots:
            names = [config.robot_name(spec.id) + "/" + key for key in (self.p.apf_r_param, self.p.apf_R_param)]
            if all(rospy.has_param(n) for n in names):
                return tuple(float(rospy.get_param(n)) for n in names)
        return None

    def on_timer(self, _event):
        markers = self.landmark_markers()
        radii = self.apf_radii()
        for rid, robot in sorted(self.robots.items()):
            markers += self.robot_markers(rid, robot, radii)
        self.pub.publish(MarkerArray(markers=markers))
        self.health.sent("/viz/markers")

    def _marker(self, ns, mid, kind, color, scale):
        m = Marker(ns=ns, id=mid, type=kind, action=Marker.ADD)
        m.header.frame_id = self.p.frame_id
        m.header.stamp = rospy.Time(0)
        m.pose.orientation.w = 1.0
        m.color = ColorRGBA(*color)
        m.scale.x = m.scale.y = m.scale.z = scale
        return m

    def _line(self, ns, mid, points, color, width):
        m = self._marker(ns, mid, Marker.LINE_STRIP, color, width)
        m.points = [Point(x, y, self.p.z_m) for x, y in points]
        return m

    def robot_markers(self, rid, robot, radii):
        color = PALETTE[(rid - 1) % len(PALETTE)]
        out = []
        for kind, alpha, width in (("ekf", 1.0, 0.015), ("truth", 0.5, 0.01), ("virtual", 0.7, 0.008)):
            if len(robot.paths[kind].points) > 1:
                out.append(self._line(kind + "_path", rid, robot.paths[kind].points, color[:3] + (alpha,), width))
        centre = robot.ekf or robot.truth
        if centre is not None and radii is not None:
            for k, radius in enumerate(radii):
                pts = viz.circle_points(centre[0], centre[1], radius, self.p.circle_segments)
                out.append(self._line("activation_r" if k == 0 else "activation_R", rid, pts, color[:3] + (0.8,), 0.01))
        if robot.virtual is not None:
            m = self._marker("virtual_robot", rid, Marker.ARROW, color[:3] + (0.6,), 0.05)
            m.scale.x, m.scale.y, m.scale.z = 0.3, 0.05, 0.05
            m.pose.position.x, m.pose.position.y, m.pose.position.z = robot.virtual[0], robot.virtual[1], self.p.z_m
            q = quaternion_from_yaw(robot.virtual[2])
            m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
            out.append(m)
        if centre is not None:
            m = self._marker("label", rid, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0, 1.0), 0.12)
            m.text = config.robot_name(rid)
            m.pose.position.x, m.pose.position.y, m.pose.position.z = centre[0], centre[1], 0.45
            out.append(m)
        m = self._marker("detections", rid, Marker.SPHERE_LIST, color[:3] + (1.0,), 0.08)
        m.points = [Point(x, y, 0.25) for _, x, y, _ in robot.detections]
        if not m.points:
            m.action = Marker.DELETE      # rviz rejects an empty SPHERE_LIST; remove the old one instead
        out.append(m)
        return out

    def landmark_markers(self):
        """The scenario's diamonds as flat boxes on the wall (ns 'landmarks')."""
        out = []
        side = self.scenario.landmarks.square_length_m * 3.0
        for lm in self.scenario.landmarks.items:
            m = self._marker("landmarks", lm.id, Marker.CUBE, (0.95, 0.95, 0.95, 1.0), side)
            m.scale.x, m.scale.y, m.scale.z = side, 0.02, side
            m.pose.position.x, m.pose.position.y, m.pose.position.z = lm.x, lm.y, lm.z
            q = quaternion_from_yaw(lm.normal_yaw + math.pi / 2.0)
            m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
            out.append(m)
        return out


PALETTE = ((0.12, 0.47, 0.71, 1.0), (1.0, 0.5, 0.05, 1.0), (0.17, 0.63, 0.17, 1.0), (0.84, 0.15, 0.16, 1.0),
           (0.58, 0.40, 0.74, 1.0), (0.55, 0.34, 0.29, 1.0))


# ----------------------------------------------------------------------------- entry point

NODES = {"experiment": ("experiment_node", ExperimentNode),
         "markers": ("markers_node", MarkersNode), "start": ("start_tool", StartTool), "stop": ("stop_tool", StopTool),
         "watchdog": ("driver_watchdog", WatchdogNode), "base_adapter": ("base_adapter", BaseAdapterNode)}
TOOLS = ("experiment", "start", "stop")     # run() to the end; the others spin


def main(kind):
    name, cls = NODES[kind]
    rospy.init_node(name)
    try:
        node = cls()
    except (config.ConfigError, ValueError) as err:
        rospy.logfatal("%s: %s", name, err)
        sys.exit(2)
    if kind in TOOLS:
        try:
            node.run()
        except RuntimeError as err:
            rospy.logfatal("%s: %s", name, err)
            sys.exit(1)
        return
    rospy.on_shutdown(lambda: rospy.loginfo("%s: rejected inputs: %d", name, node.rejected))   # fault tests read it
    rospy.spin()
