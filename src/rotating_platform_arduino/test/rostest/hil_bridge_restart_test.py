#!/usr/bin/env python3
"""HIL rostest: the bridge stopped mid-run (TX_STOP) and started again resynchronises.

The harness runs from the launch file; this test starts and stops the bridge itself.
"""
import os
import signal
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from std_msgs.msg import Float32

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hil_common as hc  # noqa: E402


class HilBridgeRestartTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node("hil_bridge_restart_test")
        self.link = rospy.get_param("hil/link")
        self.status_path = rospy.get_param("hil/status")
        self.angle = hc.AngleWatcher()
        self.goal = rospy.Publisher("platform/goal_angle", Float32, queue_size=10)
        self.bridge = None

    def tearDown(self):
        self.stop_bridge()

    def start_bridge(self):
        cmd = ["rosrun", "rotating_platform_arduino", "serial_node", "--bridge", "ours", "__name:=serial_node",
               "_port:=%s" % self.link, "_baud:=115200"]
        self.bridge = subprocess.Popen(cmd, env=dict(os.environ, ROS_NAMESPACE=rospy.get_namespace()))

    def stop_bridge(self):
        if self.bridge is not None and self.bridge.poll() is None:
            self.bridge.send_signal(signal.SIGINT)
            self.bridge.wait(timeout=15)
        self.bridge = None

    def test_restart(self):
        hc.wait_status(self.status_path)
        self.start_bridge()
        self.assertTrue(self.angle.fresh(40.0), "first bridge never got platform/joint_states")
        self.goal.publish(Float32(0.7))
        self.assertIsNotNone(self.angle.wait_for(lambda v: abs(v - 0.7) < 0.0087, 15.0))
        self.stop_bridge()
        self.assertTrue(self.angle.stops(1.0, 10.0), "platform/joint_states still flowing without a bridge")
        self.start_bridge()
        self.assertTrue(self.angle.fresh(40.0), "restarted bridge did not resynchronise")
        # the firmware kept the last goal while the host was away
        self.assertAlmostEqual(self.angle.value, 0.7, delta=0.0087)
        time.sleep(0.5)  # the restarted bridge's subscriber needs to connect
        for _ in range(20):
            self.goal.publish(Float32(-0.4))
            if self.angle.wait_for(lambda v: abs(v + 0.4) < 0.0087, 0.5) is not None:
                break
        self.assertIsNotNone(self.angle.wait_for(lambda v: abs(v + 0.4) < 0.0087, 15.0),
                             "goal after the restart not applied (last %r)" % self.angle.value)


if __name__ == "__main__":
    rostest.rosrun("rotating_platform_arduino", "hil_bridge_restart", HilBridgeRestartTest)
