#!/usr/bin/env python3
"""rostest: wall-clock world node: ground truth at 50 Hz (one per clock_step_s) that follows the robot's motion."""
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist


class TestSimWallWorld(unittest.TestCase):
    def test_ground_truth_follows_cmd_vel(self):
        poses, lock = [], threading.Lock()

        def keep(msg):
            with lock:
                poses.append((time.monotonic(), msg))

        rospy.Subscriber("/vrpn_client_node/robot1/pose", PoseStamped, keep, queue_size=200)
        cmd = rospy.Publisher("/robot1/cmd_vel_override", Twist, queue_size=1)
        deadline = time.monotonic() + 30.0
        while not poses and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertTrue(poses, "no ground truth")
        time.sleep(0.5)
        with lock:
            start = poses[-1][1].pose.position
        t0 = time.monotonic()
        twist = Twist()
        twist.linear.x = 0.1
        while time.monotonic() < t0 + 3.0:
            cmd.publish(twist)
            time.sleep(0.05)
        with lock:
            rate = sum(1 for t, _ in poses if t0 <= t < t0 + 3.0) / 3.0
            end = poses[-1][1]
        rospy.loginfo("wall-clock vrpn rate %.1f Hz", rate)
        self.assertGreater(rate, 40.0)
        self.assertEqual(end.header.frame_id, "map")
        moved = math.hypot(end.pose.position.x - start.x, end.pose.position.y - start.y)
        self.assertGreater(moved, 0.2)
        self.assertLess(moved, 0.4)


if __name__ == "__main__":
    rospy.init_node("check_sim_wall_world")
    rostest.rosrun("agv_sim", "sim_wall_world", TestSimWallWorld)
