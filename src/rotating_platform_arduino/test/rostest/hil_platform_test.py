#!/usr/bin/env python3
"""HIL rostest: roscore + simavr harness (firmware ELF + AX-12A emulator) + our bridge.

Checks goal -> emulated servo -> platform/joint_states within 0.5 deg, its stamps (the firmware's
nh.now(), the host's clock through rosserial's time sync) just before arrival, clamping of out-of-range goals,
survival of garbage on the serial line, the report of a silent servo, and resync after a device reset.
"""
import math
import os
import sys
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log
from std_msgs.msg import Float32

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hil_common as hc  # noqa: E402

HALF_DEG = math.radians(0.5)


class HilPlatformTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("hil_platform_test")
        cls.ctl = rospy.get_param("hil/ctl")
        cls.status_path = rospy.get_param("hil/status")
        cls.link = rospy.get_param("hil/link")
        cls.logs = []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m), queue_size=200)
        cls.angle = hc.AngleWatcher()
        cls.goal = rospy.Publisher("platform/goal_angle", Float32, queue_size=10)
        assert cls.angle.fresh(40.0), "no platform/joint_states from the firmware"

    def send_goal(self, rad):
        self.goal.publish(Float32(rad))

    def reach(self, target_rad, timeout_s=15.0):
        return self.angle.wait_for(lambda v: abs(v - target_rad) < HALF_DEG, timeout_s)

    def log_lines(self, text, min_level=Log.INFO):
        return [m for m in list(self.logs) if text in m.msg and m.level >= min_level]

    def test_1_goal_moves_servo_and_comes_back(self):
        n0 = len(self.angle.lags)
        for target in (0.5, -1.0, 0.0):
            self.send_goal(target)
            got = self.reach(target)
            self.assertIsNotNone(got, "platform/joint_states never within 0.5 deg of %.3f (last %r)" % (
                target, self.angle.value))
            time.sleep(0.3)  # the status file is rewritten every 0.1 s
            st = hc.read_status(self.status_path)
            self.assertAlmostEqual(hc.raw_to_rad(st["position_raw"]), target, delta=HALF_DEG)
        st = hc.read_status(self.status_path)
        self.assertEqual(st["early_switches"], 0, "direction pin switched before TXC")
        self.assertEqual(st["bytes_while_rx"], 0)
        self.assertEqual(st["reply_collisions"], 0)
        self.assertEqual(st["checksum_errors"], 0)
        self.assertGreater(st["moving_speed"], 0)  # speed control from robot/servo/max_speed_rad_s
        # stamped on the device with the host clock (time sync): the median within the limits of hil_common
        self.assertEqual(self.angle.names, ["platform_joint"])
        lags = sorted(self.angle.lags[n0:])
        median = lags[len(lags) // 2]
        self.assertGreater(median, hc.STAMP_LAG_MIN_S, "median stamp after its arrival by %.3f s" % -median)
        self.assertLess(median, hc.STAMP_LAG_MAX_S, "median stamp lag %.3f s" % median)

    def test_2_out_of_range_goals_are_clamped(self):
        self.send_goal(4.0)   # beyond +150 deg -> raw 1023
        got = self.angle.wait_for(lambda v: abs(v - hc.raw_to_rad(1023)) < HALF_DEG, 20.0)
        self.assertIsNotNone(got, "goal +4 rad not clamped to raw 1023 (last %r)" % self.angle.value)
        self.send_goal(-4.0)  # beyond -150 deg -> raw 0
        got = self.angle.wait_for(lambda v: abs(v - hc.raw_to_rad(0)) < HALF_DEG, 20.0)
        self.assertIsNotNone(got, "goal -4 rad not clamped to raw 0 (last %r)" % self.angle.value)
        st = hc.read_status(self.status_path)
        self.assertEqual(st["max_goal_raw"], 1023)
        self.assertEqual(st["min_goal_raw"], 0)
        self.assertEqual(st["range_errors"], 0, "firmware sent a goal outside the servo range")
        self.send_goal(float("nan"))  # rejected by the firmware: the servo stays where it is
        time.sleep(0.5)
        self.assertAlmostEqual(self.angle.value, hc.raw_to_rad(0), delta=HALF_DEG)
        self.send_goal(0.0)
        self.assertIsNotNone(self.reach(0.0))

    def test_3_garbage_on_the_line_is_survived(self):
        garbage = bytes(range(256)) + b"\xff\xfe\x10\x00\x00" + b"\xff\xfe\x05\x00\xfa\x64\x00junk" + os.urandom(200)
        fd = os.open(self.link, os.O_WRONLY | os.O_NOCTTY)
        try:
            os.write(fd, garbage)
        finally:
            os.close(fd)
        self.send_goal(0.8)
        self.assertIsNotNone(self.reach(0.8), "link broken by garbage (last %r)" % self.angle.value)
        self.assertEqual(self.log_lines("Lost sync"), [])
        self.send_goal(0.0)
        self.assertIsNotNone(self.reach(0.0))

    def test_4_silent_servo_is_reported(self):
        hc.command(self.ctl, "silent 1")
        end = time.time() + 15.0
        while time.time() < end and not self.log_lines("not responding", Log.ERROR):
            time.sleep(0.05)
        self.assertTrue(self.log_lines("not responding", Log.ERROR), "silent servo not reported on /rosout")
        self.assertTrue(self.angle.stops(1.0, 10.0), "platform/joint_states published without servo answers")
        hc.command(self.ctl, "silent 0")
        self.assertTrue(self.angle.fresh(15.0), "no platform/joint_states after the servo came back")
        end = time.time() + 15.0
        while time.time() < end and not self.log_lines("responding again"):
            time.sleep(0.05)
        self.assertTrue(self.log_lines("responding again"))
        self.send_goal(0.3)
        self.assertIsNotNone(self.reach(0.3))

    def test_5_device_reset_resynchronises(self):
        self.send_goal(-0.6)
        self.assertIsNotNone(self.reach(-0.6))
        hc.command(self.ctl, "reset")
        self.assertTrue(self.angle.stops(1.0, 10.0), "device still publishing after its reset")
        self.assertTrue(self.angle.fresh(40.0), "bridge did not resynchronise after the device reset")
        # the reset either cut a frame (flushed after the 5 s serial timeout) or went quiet (15 s sync loss)
        self.assertTrue(self.log_lines("Lost sync with device", Log.ERROR) or self.log_lines("Frame incomplete"))
        self.send_goal(0.2)   # the reset device starts at its default goal; new goals go through
        self.assertIsNotNone(self.reach(0.2))


if __name__ == "__main__":
    rostest.rosrun("rotating_platform_arduino", "hil_platform", HilPlatformTest)
