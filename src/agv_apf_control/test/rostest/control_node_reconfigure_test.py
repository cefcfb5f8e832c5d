#!/usr/bin/env python3
"""rostest of control_node's dynamic_reconfigure server: a gain changed at run time changes the
command as Eq. 60 predicts, an invalid combination is refused whole and the old values stay.

The start signal lies far in the past, so the virtual robot has ended (v_d = 0, omega_d = 0) and
holds its end pose; the test's fake EKF holds the robot still 1.5 cm behind that pose on its
heading, inside posture_hold_m (2 cm), where Eqs. 60-61 hold the pose: v = k1 E_x exactly (Eq. 60;
farther away the posture law drives with its own gain posture_gamma), far below the velocity
limits, and control/state carries both E_x and v.
"""
import math
import threading
import unittest

import rospy
import rostest
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Time as TimeMsg

from agv_common.transforms import yaw_from_quaternion
from agv_msgs.msg import ControlState
from control_fixture import odometry, wait_for   # this directory

BEHIND_M = 0.015        # the robot's distance behind the ended virtual robot (< posture_hold_m), m
ODOM_PERIOD_S = 0.02


class ControlReconfigureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("control_node_reconfigure_test")
        cls.lock = threading.Lock()
        cls.states, cls.virtual, cls.pose = [], [], None
        rospy.Subscriber("control/state", ControlState, cls.on_state)
        rospy.Subscriber("virtual_robot/pose", PoseStamped, lambda m: cls.virtual.append(m))
        cls.odom_pub = rospy.Publisher("ekf/odom", Odometry, queue_size=1)
        cls.start_pub = rospy.Publisher("/experiment/start", TimeMsg, queue_size=1, latch=True)
        cls.timer = rospy.Timer(rospy.Duration(ODOM_PERIOD_S), cls.publish_odom)

    @classmethod
    def tearDownClass(cls):
        cls.timer.shutdown()

    @classmethod
    def on_state(cls, msg):
        with cls.lock:
            cls.states.append(msg)

    @classmethod
    def publish_odom(cls, _event):
        if cls.pose is None:
            return
        x, y, theta = cls.pose
        msg = odometry(x, y, theta)
        cls.odom_pub.publish(msg)

    def states_after(self, t, n=10):
        """``n`` control/state messages stamped after ``t`` (rospy.Time), waiting up to 10 s."""
        def fresh():
            with self.lock:
                return [s for s in self.states if s.header.stamp > t]
        self.assertTrue(wait_for(lambda: len(fresh()) >= n, 10.0), "no control/state after the change")
        return fresh()[:n]

    def assert_law(self, k1, states):
        for s in states:
            self.assertAlmostEqual(s.e_x, BEHIND_M, delta=1e-3)
            self.assertAlmostEqual(s.e_theta, 0.0, delta=1e-3)
            self.assertAlmostEqual(s.v, k1 * s.e_x, delta=1e-9, msg="v = k1 E_x with k1 = %g" % k1)

    def test_live_gain_change_and_refusal(self):
        self.start_pub.publish(TimeMsg(rospy.Time.now() - rospy.Duration(10000.0)))
        t0 = rospy.Time.now()
        self.assertTrue(wait_for(lambda: any(m.header.stamp > t0 for m in self.virtual), 15.0),
                        "no virtual_robot/pose")
        end = self.virtual[-1].pose
        heading = yaw_from_quaternion(end.orientation.x, end.orientation.y, end.orientation.z, end.orientation.w)
        self.__class__.pose = (end.position.x - BEHIND_M * math.cos(heading),
                               end.position.y - BEHIND_M * math.sin(heading), heading)

        client = Client("control", timeout=15.0)
        config = client.get_configuration(timeout=10.0)
        self.assertEqual((config["k1"], config["R_m"], config["r_m"]), (0.25, 1.0, 0.45))   # control.yaml
        self.assert_law(0.25, self.states_after(rospy.Time.now() + rospy.Duration(0.2)))

        result = client.update_configuration({"k1": 0.5})
        self.assertEqual(result["k1"], 0.5)
        self.assertEqual(rospy.get_param("control/k1"), 0.5)
        after = self.states_after(rospy.Time.now() + rospy.Duration(0.1))
        self.assert_law(0.5, after)
        self.assertGreater(after[-1].v, 0.007)     # 0.5 x 1.5 cm: twice the start-up command

        # R_m below r_m with a new k1: refused whole, the answer and the parameter server keep the old values
        result = client.update_configuration({"k1": 1.0, "R_m": 0.3})
        self.assertEqual((result["k1"], result["R_m"]), (0.5, 1.0))
        self.assertEqual((rospy.get_param("control/k1"), rospy.get_param("control/R_m")), (0.5, 1.0))
        self.assert_law(0.5, self.states_after(rospy.Time.now() + rospy.Duration(0.1)))


if __name__ == "__main__":
    rostest.rosrun("agv_apf_control", "control_node_reconfigure", ControlReconfigureTest)
