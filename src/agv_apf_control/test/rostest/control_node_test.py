#!/usr/bin/env python3
"""rostest of control_node: the test plays robot 1's EKF (a unicycle driven by cmd_vel, 50 Hz) and
the vision (aruco/devices), and checks what the node publishes."""
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Time as TimeMsg

from agv_apf_control.virtual_robot import unicycle_motion
from control_fixture import odometry, wait_for   # this directory
from agv_msgs.msg import ControlState, DeviceDetection, DeviceDetectionArray

ODOM_PERIOD_S = 0.02


class ControlNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("control_node_test")
        cls.lock = threading.Lock()
        cls.pose = (0.5, 1.2, 0.0)
        cls.cmd = (0.0, 0.0)
        cls.cmds, cls.states, cls.virtual = [], [], []
        cls.mode = "good"           # good | nan | silent
        rospy.Subscriber("cmd_vel", Twist, cls.on_cmd)
        rospy.Subscriber("control/state", ControlState, lambda m: cls.states.append(m))
        rospy.Subscriber("virtual_robot/pose", PoseStamped, lambda m: cls.virtual.append(m))
        cls.odom_pub = rospy.Publisher("ekf/odom", Odometry, queue_size=1)
        cls.devices_pub = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=1)
        cls.start_pub = rospy.Publisher("/experiment/start", TimeMsg, queue_size=1, latch=True)
        cls.timer = rospy.Timer(rospy.Duration(ODOM_PERIOD_S), cls.step)

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.cmd = (msg.linear.x, msg.angular.z)
            cls.cmds.append((rospy.get_time(), msg.linear.x, msg.angular.z))

    @classmethod
    def step(cls, _event):
        with cls.lock:
            cls.pose = unicycle_motion(cls.pose, cls.cmd[0], cls.cmd[1], ODOM_PERIOD_S)
            x, y, theta = cls.pose
        if cls.mode == "silent":
            return
        msg = odometry(math.nan if cls.mode == "nan" else x, y, theta)
        cls.odom_pub.publish(msg)

    def last_cmd_after(self, t):
        return [c for c in self.cmds if c[0] > t]

    def test_whole_sequence(self):
        # before the start signal: zero commands, virtual robot waiting at its start pose
        self.assertTrue(wait_for(lambda: len(self.states) > 10, 10.0), "no control/state")
        self.assertTrue(all(c[1] == 0.0 and c[2] == 0.0 for c in self.cmds))
        self.assertAlmostEqual(self.virtual[-1].pose.position.x, 0.5, places=6)

        start = rospy.Time.now()
        self.start_pub.publish(TimeMsg(start))
        time.sleep(6.0)
        t = (rospy.Time.now() - start).to_sec()
        state = self.states[-1]
        self.assertAlmostEqual(state.virtual_pose.x, 0.5 + 0.05 * t, delta=0.02)
        self.assertAlmostEqual(self.virtual[-1].pose.position.x, 0.5 + 0.05 * t, delta=0.02)
        self.assertEqual(self.virtual[-1].header.frame_id, "map")
        with self.lock:
            x, y, _ = self.pose
        self.assertGreater(x, 0.6)                               # it follows the leader
        self.assertLess(math.hypot(state.virtual_pose.x - x, state.virtual_pose.y - y), 0.15)
        self.assertGreater(max(c[1] for c in self.cmds), 0.01)
        self.assertEqual(list(state.active_obstacles), [])       # nothing seen, no other robot publishes odom

        # robot 4 seen (static, 0.2 m beside the path) and an unknown id: 4 becomes active, 9 is ignored
        msg = DeviceDetectionArray()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = "robot1/base_link"
        for robot_id, gx, gy in ((4, 1.3, 1.0), (9, 1.0, 1.2)):
            d = DeviceDetection(robot_id=robot_id, method="paper")
            d.global_.x, d.global_.y = gx, gy
            msg.detections.append(d)
        self.devices_pub.publish(msg)
        self.assertTrue(wait_for(lambda: list(self.states[-1].active_obstacles) == [4], 2.0))
        self.assertGreater(self.states[-1].apf_x, 0.0)            # robot 4 ahead-right: the gradient points at it
        self.assertLess(self.states[-1].apf_y, 0.0)
        self.assertTrue(math.isfinite(self.states[-1].v))

        # issue 20: a phantom robot 2 on top of robot 1, stamped 1e5 s ahead, used to win for good;
        # rejected now (stamp window), and a report within the tolerance is kept at the node's clock
        with self.lock:
            x, y, _ = self.pose
        phantom = DeviceDetectionArray()
        phantom.header.stamp = rospy.Time.now() + rospy.Duration(1e5)
        phantom.header.frame_id = "robot1/base_link"
        d = DeviceDetection(robot_id=2, method="paper")
        d.global_.x, d.global_.y = x + 0.1, y
        phantom.detections.append(d)
        self.devices_pub.publish(phantom)
        self.assertFalse(wait_for(lambda: 2 in list(self.states[-1].active_obstacles), 1.0),
                         "a detection stamped 1e5 s ahead became an obstacle")

        # NaN estimate -> zero velocity at the next control period
        type(self).mode = "nan"
        t_nan = rospy.get_time()
        time.sleep(0.5)
        late = self.last_cmd_after(t_nan + 0.15)
        self.assertTrue(late and all(c[1] == 0.0 and c[2] == 0.0 for c in late))
        type(self).mode = "good"
        t_ok = rospy.get_time()
        self.assertTrue(wait_for(lambda: any(c[1] != 0.0 for c in self.last_cmd_after(t_ok)), 2.0))

        # silent EKF -> zero once ekf/odom is older than odom_timeout_s (0.5 s)
        type(self).mode = "silent"
        t_silent = rospy.get_time()
        time.sleep(1.2)
        late = self.last_cmd_after(t_silent + 0.7)
        self.assertTrue(late and all(c[1] == 0.0 and c[2] == 0.0 for c in late))

        # /experiment/stop (latched): zero from the next period on and held, with good odometry and even
        # when the start signal comes again
        type(self).mode = "good"
        t_ok = rospy.get_time()
        self.assertTrue(wait_for(lambda: any(c[1] != 0.0 for c in self.last_cmd_after(t_ok)), 2.0))
        stop_pub = rospy.Publisher("/experiment/stop", TimeMsg, queue_size=1, latch=True)
        stop_pub.publish(TimeMsg(rospy.Time.now()))
        t_stop = rospy.get_time()
        time.sleep(0.8)
        self.start_pub.publish(TimeMsg(rospy.Time.now()))
        time.sleep(1.0)
        late = self.last_cmd_after(t_stop + 0.3)
        self.assertGreater(len(late), 20)
        self.assertTrue(all(c[1] == 0.0 and c[2] == 0.0 for c in late), "moved after /experiment/stop")


if __name__ == "__main__":
    rostest.rosrun("agv_apf_control", "control_node_closed_loop", ControlNodeTest)
