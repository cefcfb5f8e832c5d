#!/usr/bin/env python3
"""rostest of ekf_node: 2 s of fake 50 Hz ticks (straight at ~0.1 m/s from the scenario's start
pose), one late landmark fix 3 cm to the left, one with an unknown id, and the implausible input of
issue 20 (a reading stamped 0.5 s ahead, set_pose 1000 km away, set_pose with a zero quaternion), which
must be refused and counted; asserts ekf/odom, TF, diagnostics."""
import threading
import unittest

import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry

from agv_common.transforms import yaw_from_quaternion
from agv_msgs.msg import LandmarkObservationArray, WheelTicks
from ekf_fixture import fix_msg, start_pose, straight_ticks, wait_connected   # this directory

RATE_HZ, SECONDS, SPEED = 50.0, 2.0, 0.1


class EkfNodeIO(unittest.TestCase):
    def setUp(self):
        self.odom, self.diag = [], []
        self.lock = threading.Lock()
        self.odom_sub = rospy.Subscriber("ekf/odom", Odometry, self._keep(self.odom))
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._keep(self.diag))
        self.ticks = rospy.Publisher("wheel_ticks", WheelTicks, queue_size=100)
        self.landmarks = rospy.Publisher("aruco/landmarks", LandmarkObservationArray, queue_size=10)
        self.set_pose = rospy.Publisher("set_pose", PoseWithCovarianceStamped, queue_size=10)
        self.buffer = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.start = start_pose()
        self.step, self.step_m = straight_ticks(SPEED, RATE_HZ)
        wait_connected(self, [self.ticks, self.landmarks, self.odom_sub, self.set_pose])

    def _keep(self, store):
        def callback(msg):
            with self.lock:
                store.append(msg)
        return callback

    def fix(self, stamp, landmark_id, pose):
        self.landmarks.publish(fix_msg(stamp, landmark_id, pose))

    def absurd_set_pose(self, x, y, quaternion):
        msg = PoseWithCovarianceStamped()
        msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = quaternion
        msg.pose.covariance = [1e-4 if i in (0, 7, 35) else (1.0 if i in (14, 21, 28) else 0.0) for i in range(36)]
        self.set_pose.publish(msg)

    def test_odom_tf_and_diagnostics(self):
        rate = rospy.Rate(RATE_HZ)
        n = int(SECONDS * RATE_HZ)
        stamps = []
        t0 = rospy.Time.now()
        for k in range(n + 1):
            # stamped when the encoders were read, on a regular 50 Hz schedule (as a driver's clock): the
            # wall-clock send time of a loaded machine compresses and stretches the intervals
            stamps.append(t0 + rospy.Duration(k / RATE_HZ))
            self.ticks.publish(WheelTicks(header=rospy.Header(stamp=stamps[-1]), left=k * self.step,
                                          right=k * self.step))
            if k == 20:   # a forged reading 1 s ahead (beyond the 0.25 s hold): refused, the real ones all accepted
                self.ticks.publish(WheelTicks(header=rospy.Header(stamp=rospy.Time.now() + rospy.Duration(1.0)),
                                              left=k * self.step, right=k * self.step))
            if k == 30:   # issue 20: both were accepted before and held the EKF 1000 km away
                self.absurd_set_pose(1e6, -1e6, (0.0, 0.0, 0.0, 1.0))
                self.absurd_set_pose(1.0, 1.0, (0.0, 0.0, 0.0, 0.0))
            if k == 55:   # a fix of the instant of reading 50, arriving 5 readings (100 ms) late
                x_at_50 = self.start[0] + 50 * self.step_m
                self.fix(stamps[50], 3, (x_at_50, self.start[1] + 0.03, 0.0))
                self.fix(stamps[50], 42, (x_at_50, self.start[1] + 0.5, 0.0))
            rate.sleep()
        rospy.sleep(1.5)   # the last odom and one more diagnostics period
        with self.lock:
            odom, diag = list(self.odom), list(self.diag)

        # one ekf/odom per interval (the first reading only starts the chain)
        self.assertGreaterEqual(len(odom), n - 2)
        span = (odom[-1].header.stamp - odom[0].header.stamp).to_sec()
        self.assertAlmostEqual((len(odom) - 1) / span, RATE_HZ, delta=5.0)
        last = odom[-1]
        self.assertEqual(last.header.frame_id, "map")
        self.assertEqual(last.child_frame_id, "robot1/base_link")
        self.assertEqual(last.header.stamp, stamps[-1])
        # straight along +x from the start; pulled to the left by most of the 3 cm fix
        self.assertAlmostEqual(last.pose.pose.position.x, self.start[0] + n * self.step_m, delta=0.005)
        self.assertGreater(last.pose.pose.position.y - self.start[1], 0.02)
        self.assertLess(last.pose.pose.position.y - self.start[1], 0.032)
        self.assertAlmostEqual(last.twist.twist.linear.x, n * self.step_m / (stamps[-1] - stamps[0]).to_sec(),
                               delta=0.01)
        cov = last.pose.covariance
        self.assertTrue(0.0 < cov[0] < 1e-3 and 0.0 < cov[7] < 1e-3 and 0.0 < cov[35] < 0.1)
        self.assertEqual(cov[14], 1e6)
        self.assertEqual(last.twist.covariance[7], 1e6)

        # TF chain map -> robot1/odom -> robot1/base_link equals the fused pose at its stamp
        tf = self.buffer.lookup_transform("map", "robot1/base_link", last.header.stamp, rospy.Duration(2.0))
        self.assertAlmostEqual(tf.transform.translation.x, last.pose.pose.position.x, places=6)
        self.assertAlmostEqual(tf.transform.translation.y, last.pose.pose.position.y, places=6)
        q, p = tf.transform.rotation, last.pose.pose.orientation
        self.assertAlmostEqual(yaw_from_quaternion(q.x, q.y, q.z, q.w), yaw_from_quaternion(p.x, p.y, p.z, p.w),
                               places=6)
        odom_tf = self.buffer.lookup_transform("robot1/odom", "robot1/base_link", last.header.stamp)
        self.assertAlmostEqual(odom_tf.transform.translation.x, n * self.step_m, places=6)
        self.assertAlmostEqual(odom_tf.transform.translation.y, 0.0, places=9)

        statuses = [s for a in diag for s in a.status if s.name == "robot1/ekf: estimate"]
        self.assertTrue(statuses, "no robot1/ekf diagnostics")
        self.assertEqual(statuses[-1].hardware_id, "robot1")
        values = {kv.key: kv.value for kv in statuses[-1].values}
        self.assertEqual(values["rejected/landmark_rejected_unknown_id"], "1")
        self.assertEqual(values["landmark_accepted"], "1")
        self.assertEqual(values["landmark_out_of_sequence"], "1")
        self.assertEqual(values["ticks_accepted"], str(n))
        self.assertEqual(values["rejected/ticks_rejected_stamp_future"], "1")
        self.assertEqual(values["rejected/set_pose_rejected_outside_arena"], "1")
        self.assertEqual(values["rejected/set_pose_rejected_bad_quaternion"], "1")
        self.assertEqual(values["set_pose_accepted"], "0")
        self.assertEqual(values["lockout_state"], "tracking")
        self.assertIn("in/wheel_ticks/rate_hz", values)
        self.assertGreater(float(values["std_x_m"]), 0.0)
        # the run ended 1.5 s ago: wheel_ticks (limit 0.5 s) are stale now
        self.assertEqual(statuses[-1].level, 1)
        self.assertIn("stale input: wheel_ticks", statuses[-1].message)


if __name__ == "__main__":
    rospy.init_node("ekf_node_io")
    rostest.rosrun("agv_ekf", "ekf_node_io", EkfNodeIO)
