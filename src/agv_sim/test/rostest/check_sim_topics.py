#!/usr/bin/env python3
"""rostest: two simulated robots publish the INTERFACES.md topics at their rates in sim time, the
world publishes ground truth at 50 Hz (sim.yaml vrpn_rate_hz), and cmd_vel_override (the operator mux input;
the test node is not the robot's control node, so its cmd_vel would be refused) moves the ground truth."""
import math
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float32, Int32

from agv_msgs.msg import WheelTicks

WINDOW_S = 4.0          # simulated seconds of counting


class Counter:
    def __init__(self):
        self.lock = threading.Lock()
        self.stamps, self.last = [], None

    def __call__(self, msg):
        with self.lock:
            self.stamps.append(rospy.get_time())
            self.last = msg

    def rate_hz(self, t0, t1):
        with self.lock:
            n = sum(1 for t in self.stamps if t0 <= t < t1)
        return n / (t1 - t0)


class TestSimTopics(unittest.TestCase):
    def test_topics_and_rates(self):
        topics = {}
        for n in (1, 2):
            ns = "/robot%d/" % n
            for name, kind in (("wheel_ticks", WheelTicks), ("platform/joint_states", JointState),
                               ("camera/color/image_raw", Image), ("camera/color/camera_info", CameraInfo)):
                topics[ns + name] = (kind, Counter())
            topics["/vrpn_client_node/robot%d/pose" % n] = (PoseStamped, Counter())
        topics["/clock"] = (Clock, Counter())
        topics["/sim/contact_count"] = (Int32, Counter())
        for name, (kind, counter) in topics.items():
            rospy.Subscriber(name, kind, counter, queue_size=50)
        cmd = rospy.Publisher("/robot1/cmd_vel_override", Twist, queue_size=1)
        goal = rospy.Publisher("/robot2/platform/goal_angle", Float32, queue_size=1)
        deadline = rospy.Time.now() + rospy.Duration(60.0)
        while not rospy.is_shutdown() and topics["/vrpn_client_node/robot1/pose"][1].last is None:
            rospy.sleep(0.1)
            self.assertLess(rospy.Time.now(), deadline, "no ground truth from the world node")
        start_pose = topics["/vrpn_client_node/robot1/pose"][1].last.pose.position
        t0 = rospy.get_time() + 0.5
        while rospy.get_time() < t0 + WINDOW_S:
            twist = Twist()
            twist.linear.x = 0.1
            cmd.publish(twist)
            goal.publish(Float32(0.5))
            rospy.sleep(0.05)
        t1 = t0 + WINDOW_S
        expected = {"wheel_ticks": 50.0, "platform/joint_states": 50.0, "camera/color/image_raw": 15.0,
                    "camera/color/camera_info": 15.0}
        rospy.loginfo("sim rates (sim-time Hz): %s", {k: round(c.rate_hz(t0, t1), 1) for k, (_, c) in topics.items()})
        for n in (1, 2):
            for name, hz in expected.items():
                rate = topics["/robot%d/%s" % (n, name)][1].rate_hz(t0, t1)
                self.assertAlmostEqual(rate, hz, delta=0.15 * hz, msg="/robot%d/%s at %.1f Hz" % (n, name, rate))
            rate = topics["/vrpn_client_node/robot%d/pose" % n][1].rate_hz(t0, t1)
            self.assertAlmostEqual(rate, 50.0, delta=7.5, msg="vrpn robot%d at %.1f Hz" % (n, rate))
        image = topics["/robot1/camera/color/image_raw"][1].last
        info = topics["/robot1/camera/color/camera_info"][1].last
        self.assertEqual((image.width, image.height, image.encoding), (640, 480, "mono8"))
        self.assertEqual(image.header.frame_id, "robot1/camera_color_optical_frame")
        self.assertEqual(info.header.frame_id, image.header.frame_id)
        self.assertAlmostEqual(info.K[0], 615.0)
        ticks = topics["/robot1/wheel_ticks"][1].last
        self.assertGreater(ticks.left, 0)        # robot 1 drove forward
        truth = topics["/vrpn_client_node/robot1/pose"][1].last
        self.assertEqual(truth.header.frame_id, "map")
        moved = math.hypot(truth.pose.position.x - start_pose.x, truth.pose.position.y - start_pose.y)
        self.assertGreater(moved, 0.2)           # ~0.1 m/s for > 4 s, minus the lag
        self.assertLess(moved, 0.7)
        joint = topics["/robot2/platform/joint_states"][1].last
        angle = joint.position[0]
        self.assertEqual(list(joint.name), ["platform_joint"])
        self.assertFalse(joint.header.stamp.is_zero())       # stamped with the sample's (simulated) time
        self.assertAlmostEqual(angle, 0.5, delta=0.006)   # servo reached its goal, quantized
        self.assertEqual(topics["/sim/contact_count"][1].last.data, 0)


if __name__ == "__main__":
    rospy.init_node("check_sim_topics")
    rostest.rosrun("agv_sim", "sim_topics", TestSimTopics)
