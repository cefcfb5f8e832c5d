#!/usr/bin/env python3
"""rostest of ekf_node's dynamic_reconfigure server: 1 s of fake 50 Hz ticks (straight at ~0.1 m/s
from the scenario's start pose) with a fix 3 cm to the left, which the default gate (16.266) takes;
gate_chi2 set to 0.5 live (an invalid 0 is refused, 0.5 kept), the process noise of v
set through its own entry (the parameter server keeps one list); 1 s more ticks, the count going on,
with a fix again 3 cm left of the estimate. The estimate goes on from where it was (no restart: x
= start + all the ticks, y keeps the first fix's pull) and the second fix is gated out."""
import threading
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from dynamic_reconfigure.client import Client
from nav_msgs.msg import Odometry

from agv_msgs.msg import LandmarkObservationArray, WheelTicks
from ekf_fixture import fix_msg, start_pose, straight_ticks, wait_connected   # this directory

RATE_HZ, READINGS, SPEED = 50.0, 50, 0.1


class EkfNodeReconfigure(unittest.TestCase):
    def setUp(self):
        self.odom, self.diag = [], []
        self.lock = threading.Lock()
        self.odom_sub = rospy.Subscriber("ekf/odom", Odometry, self._keep(self.odom))
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._keep(self.diag))
        self.ticks = rospy.Publisher("wheel_ticks", WheelTicks, queue_size=100)
        self.landmarks = rospy.Publisher("aruco/landmarks", LandmarkObservationArray, queue_size=10)
        self.start = start_pose()
        self.step, self.step_m = straight_ticks(SPEED, RATE_HZ)
        wait_connected(self, [self.ticks, self.landmarks, self.odom_sub])

    def _keep(self, store):
        def callback(msg):
            with self.lock:
                store.append(msg)
        return callback

    def fix(self, stamp, pose):
        self.landmarks.publish(fix_msg(stamp, 3, pose))

    def drive(self, k0, fix_y):
        """READINGS ticks k0+1 .. k0+READINGS (k0 = 0: from reading 0) on a regular schedule from now; a
        fix of reading k0+40 (the straight line's x there, y = fix_y) arrives with reading k0+45."""
        rate = rospy.Rate(RATE_HZ)
        t0, stamps = rospy.Time.now(), {}
        for k in range(k0 if k0 == 0 else k0 + 1, k0 + READINGS + 1):
            stamps[k] = t0 + rospy.Duration((k - k0) / RATE_HZ)
            self.ticks.publish(WheelTicks(header=rospy.Header(stamp=stamps[k]), left=k * self.step,
                                          right=k * self.step))
            if k == k0 + 45:
                self.fix(stamps[k0 + 40], (self.start[0] + (k0 + 40) * self.step_m, fix_y, 0.0))
            rate.sleep()
        rospy.sleep(0.5)
        with self.lock:
            return self.odom[-1]

    def test_gate_retuned_live_state_kept(self):
        first = self.drive(0, self.start[1] + 0.03)
        self.assertAlmostEqual(first.pose.pose.position.x, self.start[0] + READINGS * self.step_m, delta=0.005)
        pulled_m = first.pose.pose.position.y - self.start[1]
        self.assertGreater(pulled_m, 0.02)          # the default gate took the fix

        client = Client("ekf", timeout=15.0)
        self.assertEqual(client.get_configuration(timeout=10.0)["gate_chi2"], 16.266)   # ekf.yaml
        self.assertEqual(client.update_configuration({"gate_chi2": 0.5})["gate_chi2"], 0.5)
        self.assertEqual(client.update_configuration({"gate_chi2": 0.0})["gate_chi2"], 0.5)   # refused (> 0)
        self.assertEqual(rospy.get_param("ekf/gate_chi2"), 0.5)
        # the vector key: one entry per element in dynamic_reconfigure, one list on the parameter server
        noise = rospy.get_param("ekf/process_noise_density")
        self.assertEqual(client.update_configuration({"process_noise_density_v": 0.1})["process_noise_density_v"], 0.1)
        self.assertEqual(rospy.get_param("ekf/process_noise_density"), noise[:3] + [0.1] + noise[4:])
        self.assertEqual(client.update_configuration({"process_noise_density_x": 0.0})["process_noise_density_x"],
                         noise[0])                                                          # refused (> 0)
        self.assertEqual(rospy.get_param("ekf/process_noise_density"), noise[:3] + [0.1] + noise[4:])

        second = self.drive(READINGS, first.pose.pose.position.y + 0.03)
        # the same filter went on: every tick of both runs in x, the first fix's pull still in y, the
        # second fix (as far off as the first) gated out
        self.assertAlmostEqual(second.pose.pose.position.x, self.start[0] + 2 * READINGS * self.step_m, delta=0.005)
        self.assertAlmostEqual(second.pose.pose.position.y - self.start[1], pulled_m, delta=0.002)
        deadline = rospy.Time.now() + rospy.Duration(5.0)
        values = {}
        while rospy.Time.now() < deadline and values.get("landmark_rejected_gate", "0") == "0":
            rospy.sleep(0.2)
            with self.lock:
                statuses = [s for a in self.diag for s in a.status if s.name == "robot1/ekf: estimate"]
            values = {kv.key.replace("rejected/", ""): kv.value for kv in statuses[-1].values} if statuses else {}
        self.assertEqual(values.get("landmark_accepted"), "1")
        self.assertEqual(values.get("landmark_rejected_gate"), "1")


if __name__ == "__main__":
    rospy.init_node("ekf_node_reconfigure_test")
    rostest.rosrun("agv_ekf", "ekf_node_reconfigure", EkfNodeReconfigure)
