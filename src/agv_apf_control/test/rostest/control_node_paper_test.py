#!/usr/bin/env python3
"""rostest of control_node in perception paper mode (robot 2 of the paper scenario): no network pose
can reach the controller, camera detections do."""
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from nav_msgs.msg import Odometry

from agv_msgs.msg import ControlState, DeviceDetection, DeviceDetectionArray
from control_fixture import odometry, wait_for   # this directory

PERIOD_S = 0.02
NODE = "/robot2/control"
OTHERS = (1, 3, 4)                 # the other robots of paper_experiment


def network_topics():
    return ["/robot%d/ekf/odom" % m for m in OTHERS]


class PaperModeTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("control_node_paper_test")
        self.states = []
        rospy.Subscriber("control/state", ControlState, self.states.append)
        self.own = rospy.Publisher("ekf/odom", Odometry, queue_size=1)
        self.network = [rospy.Publisher(t, Odometry, queue_size=1) for t in network_topics()]
        self.devices = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=1)
        rospy.Timer(rospy.Duration(PERIOD_S), self.tick)

    def tick(self, _event):
        self.own.publish(odometry(3.5, 1.9, 3.14159, 1e-4))       # robot 2 at its start pose
        for pub in self.network:                                 # every other robot claims to be 0.6 m ahead
            pub.publish(odometry(2.9, 1.9, 0.0, 1e-4))

    def node_subscriptions(self):
        """Topics the node subscribes, from the master's system state and from the node's bus info."""
        master = rosgraph.Master("/control_node_paper_test")
        _, subscribers, _ = master.getSystemState()
        at_master = {topic for topic, nodes in subscribers if NODE in nodes}
        node = xmlrpc.client.ServerProxy(master.lookupNode(NODE))
        code, _, bus = node.getBusInfo("/control_node_paper_test")
        self.assertEqual(code, 1)
        inbound = {entry[3] for entry in bus if entry[2] == "i"}       # (id, peer, direction, topic, ...)
        return at_master, inbound

    def test_no_network_pose_reaches_the_controller(self):
        self.assertTrue(wait_for(lambda: len(self.states) > 20, 20.0), "no control/state")
        time.sleep(1.0)                                          # publishers known, connections settled
        at_master, inbound = self.node_subscriptions()
        self.assertIn("/robot2/ekf/odom", at_master)
        self.assertIn("/robot2/aruco/devices", at_master)
        for topic in network_topics():
            self.assertNotIn(topic, at_master, "paper mode subscribes %s" % topic)
            self.assertNotIn(topic, inbound, "paper mode receives %s" % topic)
        self.assertEqual([s for s in self.states[-20:] if list(s.active_obstacles)], [],
                         "a network pose became an obstacle in paper mode")

        # the camera sees moving robot 1 1.0 m ahead (inside R): it becomes an obstacle, and stays one
        # after the camera looks away, its r and R grown by its uncertainty (unknown speed)
        msg = DeviceDetectionArray()
        msg.header.stamp = rospy.Time.now()
        d = DeviceDetection(robot_id=1, method="paper")
        d.global_.x, d.global_.y = 2.5, 1.9
        d.relative.x = 1.0
        d.covariance[0] = d.covariance[4] = 0.02 ** 2
        msg.detections.append(d)
        self.devices.publish(msg)
        self.assertTrue(wait_for(lambda: list(self.states[-1].active_obstacles) == [1], 3.0))
        fresh = self.states[-1].apf_x
        self.assertLess(fresh, 0.0)                              # robot 1 lies towards -x: the gradient points at it
        time.sleep(2.0)                                          # unseen for 2 s: its r and R have grown
        self.assertEqual(list(self.states[-1].active_obstacles), [1])
        self.assertLess(self.states[-1].apf_x, 2.0 * fresh)


if __name__ == "__main__":
    rostest.rosrun("agv_apf_control", "control_node_paper", PaperModeTest)
