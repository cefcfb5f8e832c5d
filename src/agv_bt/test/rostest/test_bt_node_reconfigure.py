#!/usr/bin/env python3
"""rostest of bt_node's dynamic_reconfigure servers (``bt`` and ``bt/pid``).

Robot 1 stands at (0.5, 1.2, 0), platform at 0.5 rad, robot 4 reported at bearing 0.2 rad all the
time: after 1 s of landmarks the tree tracks robot 4 with goal = 0.5 - kp * 0.2 (P only: |e| is
outside the integral band). kp 0.8 -> 0.4 live gives 0.42 in the same tracking phase; kp 0 is
refused (0.4 kept); track_duration_s 60 -> 1 ends the phase that has run longer than that.
"""
import threading
import time
import unittest

import rospy
import rostest
from agv_msgs.msg import DeviceDetection, DeviceDetectionArray
from dynamic_reconfigure.client import Client
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, String

THETA_P_RAD, BEARING_RAD = 0.5, 0.2
CLOSEST = "Look towards Closest Robot"


class TestBtNodeReconfigure(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.active, self.goals = [], []      # names; (wall s, goal, active name then)
        rospy.Subscriber("bt/active", String, self.on_active)
        rospy.Subscriber("platform/goal_angle", Float32, self.on_goal)
        self.odom_pub = rospy.Publisher("ekf/odom", Odometry, queue_size=5)
        self.angle_pub = rospy.Publisher("platform/joint_states", JointState, queue_size=5)
        self.devices_pub = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=5)
        self.timer = rospy.Timer(rospy.Duration(1.0 / 15.0), self.publish_inputs)

    def tearDown(self):
        self.timer.shutdown()

    def on_active(self, msg):
        with self.lock:
            self.active.append(msg.data)

    def on_goal(self, msg):
        with self.lock:
            self.goals.append((time.monotonic(), msg.data, self.active[-1] if self.active else None))

    def publish_inputs(self, _event):
        odom = Odometry()
        odom.header.stamp = rospy.Time.now()
        odom.header.frame_id = "map"
        odom.pose.pose.position.x, odom.pose.pose.position.y = 0.5, 1.2
        odom.pose.pose.orientation.w = 1.0
        self.odom_pub.publish(odom)
        angle = JointState(name=["platform_joint"], position=[THETA_P_RAD])
        angle.header.stamp = rospy.Time.now()
        self.angle_pub.publish(angle)
        devices = DeviceDetectionArray()
        devices.header.stamp = rospy.Time.now()
        devices.header.frame_id = "robot1/base_link"
        d = DeviceDetection(robot_id=4, method="paper", bearing=BEARING_RAD)
        d.relative.x, d.relative.y = 1.0, -0.2
        devices.detections.append(d)
        self.devices_pub.publish(devices)

    def wait_for(self, condition, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                if condition():
                    return True
            time.sleep(0.05)
        return False

    def tracking_goals_after(self, t, n=5):
        self.assertTrue(self.wait_for(lambda: len([g for g in self.goals if g[0] > t and g[2] == CLOSEST]) >= n, 10.0),
                        "no tracking goals")
        with self.lock:
            return [g[1] for g in self.goals if g[0] > t and g[2] == CLOSEST][:n]

    def test_pid_gain_and_phase_length_live(self):
        self.assertTrue(self.wait_for(lambda: CLOSEST in self.active, 20.0), "robot 4 never tracked")
        for goal in self.tracking_goals_after(time.monotonic() + 0.3):
            self.assertAlmostEqual(goal, THETA_P_RAD - 0.8 * BEARING_RAD, places=4)

        pid = Client("bt/pid", timeout=15.0)
        self.assertEqual(pid.get_configuration(timeout=10.0)["kp"], 0.8)     # bt.yaml
        self.assertEqual(pid.update_configuration({"kp": 0.4})["kp"], 0.4)
        self.assertEqual(rospy.get_param("bt/pid/kp"), 0.4)
        for goal in self.tracking_goals_after(time.monotonic() + 0.3):
            self.assertAlmostEqual(goal, THETA_P_RAD - 0.4 * BEARING_RAD, places=4)
        self.assertEqual(pid.update_configuration({"kp": 0.0})["kp"], 0.4)   # refused: kp in (0, 1]
        with self.lock:
            self.assertEqual(self.active.count(CLOSEST), 1)                  # one tracking phase throughout

        phases = Client("bt", timeout=15.0)
        self.assertEqual(phases.update_configuration({"track_duration_s": 1.0})["track_duration_s"], 1.0)
        self.assertTrue(self.wait_for(lambda: self.active[-1] != CLOSEST, 5.0),
                        "the tracking phase did not end at its new length")


if __name__ == "__main__":
    rospy.init_node("test_bt_node_reconfigure")
    rostest.rosrun("agv_bt", "bt_node_reconfigure", TestBtNodeReconfigure)
