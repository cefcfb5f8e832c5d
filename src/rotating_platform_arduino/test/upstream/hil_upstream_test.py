#!/usr/bin/env python3
"""HIL rostest against upstream rosserial_python: roscore + simavr harness (firmware ELF + AX-12A
emulator) + rosserial_python's own serial_node.py on the harness's pty.

Checks that the bridge process is rosserial_python's, that it creates platform/joint_states
(sensor_msgs/JointState, the md5sum of the connection) and subscribes platform/goal_angle, that the
stamps (the firmware's nh.now()) advance 20 ms apart and are the host's clock (hil_common's limits) across
rosserial's time syncs (every 2.5 s), that the parameter and the NaN warning are relayed, the goal-to-feedback
latency of goal steps (printed; the figure is the bench's firmware.goal_to_feedback_ms.rosserial_python),
and the resync after a device reset. Skips when rosserial_python is not found (README).
"""
import math
import os
import statistics
import sys
import time
import unittest
import xmlrpc.client

import rosgraph
import roslib.packages
import rospy
import rostest
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState
from std_msgs.msg import Float32

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "rostest"))
import hil_common as hc  # noqa: E402

HALF_DEG = math.radians(0.5)
SKIP_REASON = ("upstream rosserial_python not on ROS_PACKAGE_PATH (not installed here); to run this test build "
               "rosserial_python + rosserial_msgs (noetic-devel) in a catkin workspace outside agv_ws and "
               "'source <it>/devel/setup.bash --extend' before rostest (rotating_platform_arduino README)")


def upstream_serial_node():
    try:
        return roslib.packages.find_node("rosserial_python", "serial_node.py")
    except Exception:   # rospkg.ResourceNotFound
        return []


class HilUpstreamTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.found = upstream_serial_node()
        if not cls.found:
            raise unittest.SkipTest(SKIP_REASON)
        rospy.init_node("hil_upstream_test")
        cls.ctl = rospy.get_param("hil/ctl")
        cls.status_path = rospy.get_param("hil/status")
        cls.logs = []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m), queue_size=200)
        cls.arrivals = []     # (ROS time of arrival, header stamp) of every joint state
        cls.angle = hc.AngleWatcher()
        cls.sub = rospy.Subscriber("platform/joint_states", JointState,
                                   lambda m: cls.arrivals.append((rospy.get_time(), m.header.stamp.to_sec())),
                                   queue_size=100)
        cls.goal = rospy.Publisher("platform/goal_angle", Float32, queue_size=10)
        assert cls.angle.fresh(40.0), "no platform/joint_states through rosserial_python"

    def log_lines(self, text, min_level=Log.INFO):
        return [m for m in list(self.logs) if text in m.msg and m.level >= min_level]

    def reach(self, target_rad, timeout_s=15.0):
        return self.angle.wait_for(lambda v: abs(v - target_rad) < HALF_DEG, timeout_s)

    def test_1_the_bridge_is_upstream_and_creates_both_topics(self):
        master = rosgraph.Master("/hil_upstream_test")
        uri = master.lookupNode(rospy.resolve_name("serial_node"))
        pid = xmlrpc.client.ServerProxy(uri).getPid("/hil_upstream_test")[2]
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            cmdline = f.read().replace(b"\0", b" ").decode()
        self.assertIn(os.path.dirname(self.found[0]), cmdline, "serial_node is not rosserial_python's")
        types = dict(master.getTopicTypes())
        self.assertEqual(types.get(rospy.resolve_name("platform/joint_states")), "sensor_msgs/JointState")
        conns = self.sub.impl.connections
        self.assertTrue(conns, "no connection to the joint states' publisher")
        self.assertEqual(conns[0].header["md5sum"], JointState._md5sum)
        self.assertEqual(conns[0].header["callerid"], rospy.resolve_name("serial_node"))
        _pubs, subs, _srvs = master.getSystemState()
        goal_subs = dict(subs).get(rospy.resolve_name("platform/goal_angle"), [])
        self.assertIn(rospy.resolve_name("serial_node"), goal_subs)
        self.assertEqual(self.angle.names, ["platform_joint"])

    def test_2_stamps_advance_with_time_sync(self):
        n0 = len(self.arrivals)
        time.sleep(8.0)                     # three of the firmware's time requests (every 2.5 s)
        got = self.arrivals[n0:]
        self.assertGreater(len(got), 100, "joint states at %.1f Hz" % (len(got) / 8.0))
        stamps = [s for _a, s in got]
        steps = [b - a for a, b in zip(stamps, stamps[1:])]
        self.assertTrue(all(d > 0 for d in steps), "stamps not increasing: %r" % [d for d in steps if d <= 0][:5])
        self.assertAlmostEqual(statistics.median(steps), 0.020, delta=0.002)
        # before and after time syncs the stamps are the host's clock: the median arrival - stamp within
        # hil_common's limits (a few ms on an idle machine, see there)
        for part in (got[:len(got) // 3], got[-len(got) // 3:]):
            lag = statistics.median(a - s for a, s in part)
            self.assertGreater(lag, hc.STAMP_LAG_MIN_S, "median arrival - stamp %.3f s" % lag)
            self.assertLess(lag, hc.STAMP_LAG_MAX_S, "median arrival - stamp %.3f s" % lag)
        print("stamp step median %.1f ms, arrival - stamp median %.1f ms p90 %.1f ms" % (
            1e3 * statistics.median(steps), 1e3 * statistics.median([a - s for a, s in got]),
            1e3 * sorted(a - s for a, s in got)[int(0.9 * len(got))]))

    def test_3_parameter_and_nan_warning_are_relayed(self):
        st = hc.wait_status(self.status_path)
        self.assertEqual(st["moving_speed"], 172, "Moving Speed from robot/servo/max_speed_rad_s 2.0")
        self.goal.publish(Float32(float("nan")))
        end = time.time() + 10.0
        while time.time() < end and not self.log_lines("NaN rejected", Log.WARN):
            time.sleep(0.05)
        lines = self.log_lines("NaN rejected", Log.WARN)
        self.assertTrue(lines, "the firmware's NaN warning did not reach /rosout")
        self.assertEqual(lines[0].name, rospy.resolve_name("serial_node"))

    def test_4_goal_steps_reach_the_servo_and_come_back(self):
        latencies = []
        for i in range(6):
            target = 0.2 if i % 2 == 0 else 0.0
            start = self.angle.value
            direction = 1.0 if target > start else -1.0
            t0 = time.time()
            self.goal.publish(Float32(target))
            moved = self.angle.wait_for(lambda v, s=start, d=direction: (v - s) * d > 1e-3, 5.0)
            self.assertIsNotNone(moved, "no feedback towards goal %.1f" % target)
            latencies.append(1e3 * (time.time() - t0))
            self.assertIsNotNone(self.reach(target), "never within 0.5 deg of %.1f" % target)
            time.sleep(0.3)
        st = hc.read_status(self.status_path)
        self.assertAlmostEqual(hc.raw_to_rad(st["position_raw"]), 0.0, delta=HALF_DEG)
        self.assertEqual(st["early_switches"] + st["bytes_while_rx"] + st["reply_collisions"], 0)
        print("goal -> first moved feedback: median %.1f ms over %d steps (%s)" % (
            statistics.median(latencies), len(latencies), ", ".join("%.0f" % v for v in latencies)))

    def test_5_device_reset_resynchronises(self):
        self.goal.publish(Float32(-0.6))
        self.assertIsNotNone(self.reach(-0.6))
        hc.command(self.ctl, "reset")
        self.assertTrue(self.angle.stops(1.0, 10.0), "device still publishing after its reset")
        self.assertTrue(self.angle.fresh(40.0), "rosserial_python did not resynchronise after the device reset")
        self.goal.publish(Float32(0.2))
        self.assertIsNotNone(self.reach(0.2))


if __name__ == "__main__":
    rostest.rosrun("rotating_platform_arduino", "hil_upstream", HilUpstreamTest)
