#!/usr/bin/env python3
"""rostest of control_node with perception network (robot 2 of the paper scenario)."""
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry

from control_fixture import odometry, wait_for   # this directory

from agv_msgs.msg import ControlState, DeviceDetection, DeviceDetectionArray

PERIOD_S = 0.02
VARIANCE = 1e-4                              # x, y, yaw variances: 1 cm, 1 cm, 0.01 rad




class NetworkObstacleTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("control_node_network_test")
        self.states = []
        self.robot1_on = True
        rospy.Subscriber("control/state", ControlState, self.states.append)
        self.own = rospy.Publisher("ekf/odom", Odometry, queue_size=1)
        self.robot1 = rospy.Publisher("/robot1/ekf/odom", Odometry, queue_size=1)
        self.devices = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=1)
        rospy.Timer(rospy.Duration(PERIOD_S), self.tick)

    def tick(self, _event):
        self.own.publish(odometry(3.5, 1.9, 3.14159, VARIANCE))   # robot 2 at its start pose
        if self.robot1_on:
            self.robot1.publish(odometry(2.7, 2.1, 3.14159, VARIANCE))   # moving robot 1, 0.82 m away

    def test_network_obstacles(self):
        self.assertTrue(wait_for(lambda: self.states and list(self.states[-1].active_obstacles) == [1], 10.0),
                        "robot 1 from /robot1/ekf/odom never became an obstacle")
        state = self.states[-1]
        self.assertLess(state.apf_x, 0.0)                        # robot 1 lies towards -x, +y
        self.assertGreater(state.apf_y, 0.0)
        # a camera detection of robot 4 right next to robot 2 is ignored in network mode (not subscribed)
        msg = DeviceDetectionArray()
        msg.header.stamp = rospy.Time.now()
        d = DeviceDetection(robot_id=4, method="paper")
        d.global_.x, d.global_.y = 3.2, 1.9
        msg.detections.append(d)
        self.devices.publish(msg)
        time.sleep(0.5)
        self.assertEqual(list(self.states[-1].active_obstacles), [1])
        # robot 1 falls silent: forgotten after obstacle_memory_s = 1 s (a static robot would be kept)
        self.robot1_on = False
        silent = time.monotonic()
        self.assertTrue(wait_for(lambda: self.states and list(self.states[-1].active_obstacles) == [], 3.0))
        self.assertGreater(time.monotonic() - silent, 0.8)


if __name__ == "__main__":
    rostest.rosrun("agv_apf_control", "control_node_network", NetworkObstacleTest)
