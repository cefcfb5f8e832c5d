#!/usr/bin/env python3
"""Shortened experiment: EKF position error within bound for the moving robots, no contact between robots."""
import sys
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Int32

from agv_common import config
from agv_common.transforms import yaw_from_quaternion

from agv_bringup import evaluation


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
        for rid in self.truth:
            name = config.robot_name(rid)
            rospy.Subscriber("/vrpn_client_node/%s/pose" % name, PoseStamped,
                             lambda m, r=rid: self.truth[r].append(_row(m.header.stamp.to_sec(), m.pose)))
            rospy.Subscriber("/%s/ekf/odom" % name, Odometry,
                             lambda m, r=rid: self.ekf[r].append(_row(m.header.stamp.to_sec(), m.pose.pose)))
        rospy.Subscriber("/sim/contact_count", Int32, lambda m: self.sim_contacts.append(m.data))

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


if __name__ == "__main__":
    rostest.rosrun("agv_bringup", "short_experiment", ShortExperiment, sys.argv)
