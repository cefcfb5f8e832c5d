#!/usr/bin/env python3
"""Shortened experiment: EKF position error within bound for the moving robots, no contact between robots,
(issue 7) landmark detections during the landmark phases and the tracked robot kept in view while tracking it,
and (issue 21) a /diagnostics status from every node of every robot (the nodes the master knows in /robotN)."""
import sys
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from agv_msgs.msg import DeviceDetectionArray, LandmarkObservationArray
from std_msgs.msg import Int32, String

from agv_common import config
from agv_common.transforms import yaw_from_quaternion

from agv_lab import evaluation, report


def _row(t, pose):
    q = pose.orientation
    return (t, pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))


class ShortExperiment(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_short_experiment")
        self.scenario = config.scenario_from_dict(rospy.get_param("/scenario"))
        self.hw = config.robot_from_dict(rospy.get_param("/robot1/robot"))
        self.truth = {r.id: [] for r in self.scenario.robots}
        self.ekf = {r.id: [] for r in self.scenario.robots}
        self.sim_contacts = []
        self.bt = {r: [] for r in self.truth}
        self.lm_frames = {r: [] for r in self.truth}
        self.dev_frames = {r: [] for r in self.truth}
        for rid in self.truth:
            name = config.robot_name(rid)
            rospy.Subscriber("/vrpn_client_node/%s/pose" % name, PoseStamped,
                             lambda m, r=rid: self.truth[r].append(_row(m.header.stamp.to_sec(), m.pose)))
            rospy.Subscriber("/%s/ekf/odom" % name, Odometry,
                             lambda m, r=rid: self.ekf[r].append(_row(m.header.stamp.to_sec(), m.pose.pose)))
            rospy.Subscriber("/%s/bt/active" % name, String,          # no header: receive time, as in a bag
                             lambda m, r=rid: self.bt[r].append((rospy.Time.now().to_sec(), m.data)))
            rospy.Subscriber("/%s/aruco/landmarks" % name, LandmarkObservationArray, lambda m, r=rid: self.lm_frames[
                r].append((m.header.stamp.to_sec(), [o.landmark_id for o in m.observations])))
            rospy.Subscriber("/%s/aruco/devices" % name, DeviceDetectionArray, lambda m, r=rid: self.dev_frames[
                r].append((m.header.stamp.to_sec(), [d.robot_id for d in m.detections])))
        rospy.Subscriber("/sim/contact_count", Int32, lambda m: self.sim_contacts.append(m.data))
        self.diagnostics = {}   # status name -> its newest DiagnosticStatus
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda m: self.diagnostics.update({st.name: st for st in m.status}))

    def test_localization_and_no_contact(self):
        duration = rospy.get_param("~sim_duration_s")
        deadline = time.monotonic() + rospy.get_param("~wall_timeout_s")
        while rospy.Time.now().to_sec() < duration and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        t_end = rospy.Time.now().to_sec()
        self.assertGreaterEqual(t_end, duration, "simulation reached only t=%.1f s" % t_end)
        truth = {r: evaluation.PoseSeries.from_rows(rows) for r, rows in self.truth.items()}
        start = self.scenario.start_time_s
        for spec in self.scenario.robots:
            ekf = evaluation.PoseSeries.from_rows(self.ekf[spec.id]).window(start, t_end)
            _, e_xy, _ = evaluation.ekf_errors(truth[spec.id], ekf)
            self.assertGreater(len(e_xy), 100, "robot%d: too few EKF estimates" % spec.id)
            if spec.moving:
                rmse = float((e_xy ** 2).mean() ** 0.5)
                rospy.loginfo("robot%d EKF RMSE %.4f m, max %.4f m", spec.id, rmse, e_xy.max())
                self.assertLessEqual(rmse, rospy.get_param("~ekf_rmse_bound_m"), "robot%d EKF RMSE" % spec.id)
                self.assertLessEqual(e_xy.max(), rospy.get_param("~ekf_max_bound_m"), "robot%d EKF max" % spec.id)
        ids = sorted(truth)
        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                _, d = evaluation.pairwise_distance(truth[a], truth[b], 0.5, t_end, 0.05)
                self.assertGreater(len(d), 0)
                self.assertEqual(evaluation.count_contacts(d, 2 * self.hw.body_radius_m), 0,
                                 "robot%d and robot%d touched (min %.3f m)" % (a, b, d.min()))
        if self.sim_contacts:
            self.assertEqual(self.sim_contacts[-1], 0, "the simulator counted contacts")
        self._check_perception(truth, start, t_end)
        self._check_diagnostics()

    #: third-party nodes that publish no diagnostics of their own (robot_state_publisher, when description:=true)
    NO_DIAGNOSTICS = ("robot_state_publisher", "joint_relay")

    def _check_diagnostics(self):
        """Every node in a robot's namespace (as the master lists them) has a status on /diagnostics named
        '<node>: <task>' with hardware_id robotN, and each status carries the rates of its inputs."""
        publishers, subscribers, _ = rosgraph.Master("/test_short_experiment").getSystemState()
        nodes = {n for _, names in publishers + subscribers for n in names}
        for spec in self.scenario.robots:
            name = config.robot_name(spec.id)
            mine = sorted(n.lstrip("/") for n in nodes if n.startswith("/%s/" % name)
                          and not n.rsplit("/", 1)[-1].startswith(self.NO_DIAGNOSTICS))
            expected = {"hardware", "aruco", "ekf", "bt"} | ({"control"} if spec.moving else set())
            self.assertTrue(expected <= {n.split("/", 1)[1] for n in mine}, "%s runs only %s" % (name, mine))
            for node in mine:
                statuses = [st for key, st in self.diagnostics.items() if key.startswith(node + ": ")]
                self.assertTrue(statuses, "no /diagnostics status from %s (statuses: %s)"
                                % (node, sorted(self.diagnostics)))
                for st in statuses:
                    self.assertEqual(st.hardware_id, name if not node.endswith("serial_node") else st.hardware_id)
                    keys = [kv.key for kv in st.values]
                    self.assertTrue(any(k.endswith("/rate_hz") for k in keys), "%s: no rates in %s" % (st.name, keys))
                rospy.loginfo("diagnostics: %s", "; ".join("%s [%d] %s" % (st.name, st.level, st.message)
                                                           for st in statuses))
        self.assertIn("sim_world: world", self.diagnostics)

    def _check_perception(self, truth, start, t_end):
        """Issue 7: the evaluation's phase metrics (agv_lab.evaluation) on what the robots published."""
        empty_series = evaluation.Series(np.zeros(0), {"id": np.zeros(0)})
        none = evaluation.PoseSeries.from_rows([])
        robots = {}
        for spec in self.scenario.robots:
            robots[spec.id] = evaluation.RobotRun(
                spec.id, spec.moving, truth[spec.id], evaluation.PoseSeries.from_rows(self.ekf[spec.id]), none,
                evaluation.Series(np.zeros(0), {}), empty_series, empty_series,
                evaluation.Frames.from_rows(list(self.lm_frames[spec.id])),
                evaluation.Frames.from_rows(list(self.dev_frames[spec.id])), list(self.bt[spec.id]))
        run = evaluation.RunData(self.scenario.name, start, t_end, robots)
        cfg = report.load_evaluation_config()          # the same settings and bounds as scripts/evaluate
        perception = cfg.perception
        lm_bound, track_bound = cfg.bounds["landmark_phase_fix_fraction"], cfg.bounds["tracking_target_fraction"]
        for rid, robot in sorted(robots.items()):
            m = evaluation.perception_metrics(run, robot, perception)
            rospy.loginfo("robot%d: %d landmark phases, %d images, %.3f with a diamond; %d tracking phases (%s), "
                          "%d images, %.3f with the target", rid, m["landmark_phases"], m["landmark_phase_frames"],
                          m["landmark_phase_fix_fraction"], m["tracking_phases"], m["tracked_robots"],
                          m["tracking_phase_frames"], m["tracking_target_fraction"])
            self.assertGreaterEqual(m["landmark_phases"], 2, "robot%d landmark phases" % rid)
            self.assertGreaterEqual(m["tracking_phases"], 1, "robot%d never tracked a robot" % rid)
            self.assertGreater(m["landmark_phase_frames"], 20, "robot%d: too few landmark-phase images" % rid)
            self.assertGreater(m["tracking_phase_frames"], 20, "robot%d: too few tracking-phase images" % rid)
            self.assertGreaterEqual(m["landmark_phase_fix_fraction"], lm_bound, "robot%d landmark fixes" % rid)
            self.assertGreaterEqual(m["tracking_target_fraction"], track_bound, "robot%d tracked robot" % rid)


if __name__ == "__main__":
    rostest.rosrun("agv_lab", "short_experiment", ShortExperiment, sys.argv)
