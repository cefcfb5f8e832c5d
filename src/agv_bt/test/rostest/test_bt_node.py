#!/usr/bin/env python3
"""rostest of bt_node: fake ekf/odom, platform/joint_states and aruco/devices in, goal angles and bt/active out.

Robot 1 stands at (0.5, 1.2, 0) facing +x with its platform at 0.5 rad. Robot 4 is reported at
bearing 0.2 rad (and an unknown robot 99, which must be rejected) until the node tracks it, plus
0.5 s; then nothing. Expected: landmarks (goal = landmark 1 at atan2(1.8, 0.1)), closest robot
(goal = 0.5 - kp * 0.2: P only, |e| is outside the integral band), straight (goal 0) once robot 4
has been lost for 1 s, then landmarks again. A NaN odometry message on the way must not stop it,
nor the implausible input of issue 20: a platform angle of 1e30 after every good one (ignored: the
goals keep the servo's 0.5 rad), and, once the devices stop, a phantom robot 4 stamped 1e5 s ahead
(rejected: the sighting would never expire and the tree would track it for good).
"""
import math
import threading
import unittest

import rospy
import rostest
from agv_msgs.msg import DeviceDetection, DeviceDetectionArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32, String

LANDMARK_1_RAD = math.atan2(1.8, 0.1)
THETA_P_RAD = 0.5
BEARING_RAD = 0.2
KP = 0.8
LANDMARKS, CLOSEST, STRAIGHT = "Look towards Landmarks", "Look towards Closest Robot", "Look straight"


class TestBtNode(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.active = []            # (t, name)
        self.goals = []             # (t, goal, active at that time)
        self.devices_on = True
        self.stop_devices_at = None
        rospy.Subscriber("bt/active", String, self.on_active)
        rospy.Subscriber("platform/goal_angle", Float32, self.on_goal)
        self.snapshots = []         # bt/tree: py_trees' drawing with each node's status
        rospy.Subscriber("bt/tree", String, lambda msg: self.snapshots.append(msg.data))
        self.odom_pub = rospy.Publisher("ekf/odom", Odometry, queue_size=5)
        self.angle_pub = rospy.Publisher("platform/joint_states", JointState, queue_size=5)
        self.devices_pub = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=5)

    def on_active(self, msg):
        with self.lock:
            self.active.append((rospy.get_time(), msg.data))
            if msg.data == CLOSEST and self.stop_devices_at is None:
                self.stop_devices_at = rospy.get_time() + 0.5

    def on_goal(self, msg):
        with self.lock:
            self.goals.append((rospy.get_time(), msg.data, self.active[-1][1] if self.active else None))

    def publish_inputs(self, nan=False):
        odom = Odometry()
        odom.header.stamp = rospy.Time.now()
        odom.header.frame_id = "map"
        odom.pose.pose.position.x = float("nan") if nan else 0.5
        odom.pose.pose.position.y = 1.2
        odom.pose.pose.orientation.w = 1.0
        self.odom_pub.publish(odom)
        for value in (THETA_P_RAD, 1e30):        # 1e30: outside the servo range, refused
            angle = JointState(name=["platform_joint"], position=[value])
            angle.header.stamp = rospy.Time.now()
            self.angle_pub.publish(angle)
        with self.lock:
            stop = self.stop_devices_at
        devices = DeviceDetectionArray()
        devices.header.stamp = rospy.Time.now()
        devices.header.frame_id = "robot1/base_link"
        if stop is None or rospy.get_time() < stop:
            for robot_id in (4, 99):
                d = DeviceDetection(robot_id=robot_id, method="paper", bearing=BEARING_RAD)
                d.relative.x, d.relative.y = 1.0, -0.2
                devices.detections.append(d)
        self.devices_pub.publish(devices)
        if stop is not None and rospy.get_time() >= stop:
            phantom = DeviceDetectionArray()
            phantom.header.stamp = rospy.Time.now() + rospy.Duration(1e5)
            phantom.header.frame_id = "robot1/base_link"
            d = DeviceDetection(robot_id=4, method="paper", bearing=BEARING_RAD)
            d.relative.x, d.relative.y = 1.0, -0.2
            phantom.detections.append(d)
            self.devices_pub.publish(phantom)

    def test_sequence(self):
        rate = rospy.Rate(15.0)
        deadline = rospy.get_time() + 25.0
        k = 0
        while not rospy.is_shutdown() and rospy.get_time() < deadline:
            self.publish_inputs(nan=(k == 20))
            k += 1
            with self.lock:
                names = [a for _, a in self.active]
            if names[-4:] == [LANDMARKS, CLOSEST, STRAIGHT, LANDMARKS]:
                break
            rate.sleep()
        with self.lock:
            names = [a for _, a in self.active]
            goals = list(self.goals)
            times = dict((a, t) for t, a in reversed(self.active))   # first time of each name
        self.assertEqual(names, [LANDMARKS, CLOSEST, STRAIGHT, LANDMARKS])
        # the snapshot topic shows each phase as the running leaf ("--> NAME [*]") while it ran
        for name in (LANDMARKS, CLOSEST, STRAIGHT):
            self.assertTrue(any("--> %s [*]" % name in snap for snap in self.snapshots), name)
        by_phase = {}
        for _, goal, active in goals:
            by_phase.setdefault(active, []).append(goal)
        # drop the tick at each switch (the goal and the active name arrive on two topics)
        self.assertAlmostEqual(sorted(by_phase[LANDMARKS])[len(by_phase[LANDMARKS]) // 2], LANDMARK_1_RAD, places=4)
        self.assertAlmostEqual(sorted(by_phase[CLOSEST])[len(by_phase[CLOSEST]) // 2],
                               THETA_P_RAD - KP * BEARING_RAD, places=4)
        self.assertAlmostEqual(sorted(by_phase[STRAIGHT])[len(by_phase[STRAIGHT]) // 2], 0.0, places=6)
        # timing: 1 s of landmarks; tracking ends 1 s after the devices stopped (lost timeout)
        self.assertAlmostEqual(times[CLOSEST] - times[LANDMARKS], 1.0, delta=0.25)
        self.assertAlmostEqual(times[STRAIGHT] - self.stop_devices_at, 1.0, delta=0.3)
        # goal published every tick (10 Hz) throughout
        span = goals[-1][0] - goals[0][0]
        self.assertGreater(len(goals) / span, 8.0)
        self.assertLess(len(goals) / span, 12.5)


if __name__ == "__main__":
    rospy.init_node("test_bt_node")
    rostest.rosrun("agv_bt", "bt_node_sequence", TestBtNode)
