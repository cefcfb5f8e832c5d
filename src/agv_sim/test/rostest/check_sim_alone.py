#!/usr/bin/env python3
"""rostest: a hardware node without the world node, in wall-clock time, keeps publishing."""
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32

from agv_msgs.msg import WheelTicks


class TestSimAlone(unittest.TestCase):
    def test_runs_without_the_world(self):
        got = {"ticks": [], "angle": [], "image": []}
        lock = threading.Lock()

        def keep(key):
            def callback(msg):
                with lock:
                    got[key].append((time.monotonic(), msg))
            return callback

        rospy.Subscriber("/robot3/wheel_ticks", WheelTicks, keep("ticks"), queue_size=100)
        rospy.Subscriber("/robot3/platform/joint_states", JointState, keep("angle"), queue_size=100)
        rospy.Subscriber("/robot3/camera/color/image_raw", Image, keep("image"), queue_size=5)
        cmd = rospy.Publisher("/robot3/cmd_vel_override", Twist, queue_size=1)
        goal = rospy.Publisher("/robot3/platform/goal_angle", Float32, queue_size=1)
        deadline = time.monotonic() + 30.0
        while not got["image"] and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertTrue(got["image"], "no image without the world node")
        t0 = time.monotonic()
        twist = Twist()
        twist.angular.z = 0.5
        while time.monotonic() < t0 + 3.0:
            cmd.publish(twist)
            goal.publish(Float32(-0.4))
            time.sleep(0.05)
        with lock:
            rates = {k: sum(1 for t, _ in v if t0 + 0.5 <= t < t0 + 3.0) / 2.5 for k, v in got.items()}
            ticks, angle = got["ticks"][-1][1], got["angle"][-1][1].position[0]
        rospy.loginfo("alone, wall-clock rates (Hz): %s", rates)
        self.assertGreater(rates["ticks"], 40.0)
        self.assertGreater(rates["angle"], 40.0)
        self.assertGreater(rates["image"], 10.0)
        self.assertGreater(ticks.right, 0)                # turning left: right wheel forward
        self.assertLess(ticks.left, 0)
        self.assertAlmostEqual(angle, -0.4, delta=0.006)


if __name__ == "__main__":
    rospy.init_node("check_sim_alone")
    rostest.rosrun("agv_sim", "sim_alone", TestSimAlone)
