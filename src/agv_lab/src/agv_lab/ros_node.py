"""The ROS side of agv_lab (the lab PC): the only module of the package importing rospy and messages.

Two nodes, one ``main(kind)``:
- ``experiment``: publishes ``/experiment/start`` (std_msgs/Time, latched) at the scenario's
  start_time_s, prints a progress line, and ends a timed run (the node is ``required``).
- ``markers``: ``/viz/markers`` (visualization_msgs/MarkerArray) for rviz: APF activation
  circles, EKF / ground-truth / virtual paths, virtual robots, detected devices.

Both report on /diagnostics through diagnostic_updater (agv_common.diagnostics, every
``agv_bringup.ros_node.DIAGNOSTICS_PERIOD_S``): ``experiment: run`` (phase, simulated time, real-time
factor), ``markers: markers`` (the robots' input rates, ``/viz/markers``' rate, rejected inputs by kind).
"""
import collections
import math
import sys
import time

import rospy
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import ColorRGBA
from std_msgs.msg import Time as TimeMsg
from visualization_msgs.msg import Marker, MarkerArray

from agv_common import config, diagnostics
from agv_common.transforms import quaternion_from_yaw, yaw_from_quaternion

from agv_bringup.ros_node import fill_status, make_updater, private_params, required_param, run_node

from agv_lab import launch_gen, progress, viz

from agv_msgs.msg import DeviceDetectionArray


# ----------------------------------------------------------------------------- experiment

class ExperimentNode:
    """Start signal and timekeeper of a run (DEVELOPING.md, 'Experiment start signal')."""

    def __init__(self):
        self.scenario = config.scenario_from_dict(required_param("/scenario", "scenario YAML"))
        p = progress.ExperimentParams.from_dict(private_params("experiment_node"))
        if rospy.has_param("/team/robots"):       # set by a generated team launch (agv_lab.launch_gen)
            wrong = launch_gen.team_mismatch(self.scenario, rospy.get_param("/team/robots"),
                                             rospy.get_param("/team/moving", []))
            if wrong:
                raise config.ConfigError(wrong)
        self.duration_s = p.duration_s if p.duration_s > 0.0 else self.scenario.duration_s
        self.shutdown_at_end = p.shutdown_at_end
        self.progress_period_s, self.clock_timeout_s = p.progress_period_s, p.clock_timeout_s
        self.sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.pub = rospy.Publisher("/experiment/start", TimeMsg, queue_size=1, latch=True)
        self.state = {"phase": "waiting for the clock", "t_s": 0.0, "real_time_factor": 0.0}
        self.updater = make_updater("lab")
        self.updater.add("run", self.diagnose)

    def diagnose(self, stat):
        """diagnostic_updater task: the run's phase (waiting for the clock, before the start, running,
        ended), its simulated time since the start of the clock and the real-time factor so far."""
        report = diagnostics.Report(diagnostics.OK, self.state["phase"])
        for key in ("t_s", "real_time_factor"):
            report.add(key, self.state[key])
        report.add("duration_s", self.duration_s)
        return fill_status(stat, report)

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
        self.p = viz.MarkerParams.from_dict(private_params("markers_node"))
        self.scenario = config.scenario_from_dict(required_param("/scenario", "scenario YAML"))
        self.robots = {spec.id: RobotViz(spec, self.p) for spec in self.scenario.robots}
        self.rejected = 0                          # rejected inputs (the fault tests read the shutdown line)
        self.reasons = collections.Counter()       # ... by kind, for /diagnostics
        self.health = diagnostics.NodeHealth(rospy.get_time)
        self.updater = make_updater("lab")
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
        return fill_status(stat, self.health.report(dict(self.reasons)))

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

NODES = {"experiment": ("experiment_node", ExperimentNode), "markers": ("markers_node", MarkersNode)}
TOOLS = ("experiment",)     # run() to the end; markers spins


def main(kind):
    run_node(kind, NODES, TOOLS)
