#!/usr/bin/env python3
"""The start tool publishes /experiment/start only once every scenario robot's ekf/odom is alive and
localized; the driver watchdog names each silent driver topic on /rosout; the base adapter integrates a
base's odometry into wheel_ticks. Each of the three reports on /diagnostics (diagnostic_updater): the start
tool WARN naming who is not ready, then OK; the watchdog ERROR naming the silent topics; the base
adapter its input and output rates, then WARN when the base goes silent."""
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from std_msgs.msg import Time as TimeMsg

from agv_msgs.msg import WheelTicks

from agv_common import config

LOCALIZED_STD, LOST_STD = 0.02, 0.10     # m and rad; start.yaml's limits are 0.05


class RealRunTools(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_real_run_tools")
        cls.ids = [r.id for r in config.scenario_from_dict(rospy.get_param("/scenario")).robots]
        cls.std = {rid: LOCALIZED_STD for rid in cls.ids}
        cls.std[cls.ids[1]] = LOST_STD            # robot 2 not localized, the last robot silent at first
        cls.silent = {cls.ids[-1]}
        cls.starts, cls.logs = [], []
        rospy.Subscriber("/experiment/start", TimeMsg, lambda m: cls.starts.append((rospy.Time.now(), m.data)))
        rospy.Subscriber("/rosout", Log, cls.logs.append)
        cls.diags = []     # (ROS time, DiagnosticStatus) of every status received
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda m: cls.diags.extend((rospy.Time.now(), st) for st in m.status))
        cls.pubs = {rid: rospy.Publisher("/robot%d/ekf/odom" % rid, Odometry, queue_size=1) for rid in cls.ids}
        threading.Thread(target=cls.play, daemon=True).start()

    @classmethod
    def play(cls):
        while not rospy.is_shutdown():
            for rid, pub in cls.pubs.items():
                if rid in cls.silent:
                    continue
                msg = Odometry()
                msg.header.stamp = rospy.Time.now()
                msg.header.frame_id = "map"
                var = cls.std[rid] ** 2
                msg.pose.covariance = [0.0] * 36
                msg.pose.covariance[0] = msg.pose.covariance[7] = msg.pose.covariance[35] = var
                pub.publish(msg)
            time.sleep(0.05)

    def statuses(self, name, since=None):
        return [st for t, st in list(self.diags) if st.name == name and (since is None or t >= since)]

    def wait_status(self, name, predicate, timeout_s=10.0, since=None):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            hits = [st for st in self.statuses(name, since) if predicate(st)]
            if hits:
                return hits[-1]
            time.sleep(0.1)
        return None

    def test_start_waits_for_every_robot(self):
        # robot 4 never published, robot 2 is not localized yet (setUpClass): no start
        time.sleep(4.0)
        self.assertEqual(self.starts, [], "start published while robots were missing or not localized")
        waiting = self.wait_status("start_tool: readiness", lambda st: st.level == st.WARN)
        self.assertIsNotNone(waiting, "no WARN from the start tool on /diagnostics while it waits")
        self.assertIn("robot%d not localized" % self.ids[1], waiting.message)
        self.assertIn("robot%d no ekf/odom yet" % self.ids[-1], waiting.message)
        # robot 4 alive but robot 2 still lost: still no start
        type(self).silent = set()
        time.sleep(2.0)
        self.assertEqual(self.starts, [])
        # robot 2 localized: the start comes, lead_s in the future, latched
        self.std[self.ids[1]] = LOCALIZED_STD
        t_ready = rospy.Time.now()
        deadline = time.monotonic() + 5.0
        while not self.starts and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertTrue(self.starts, "no start once every robot was localized")
        received, start = self.starts[0]
        lead = rospy.get_param("/start_tool/lead_s")
        self.assertGreaterEqual(start, t_ready)
        self.assertAlmostEqual((start - received).to_sec(), lead, delta=0.5)
        late = []
        rospy.Subscriber("/experiment/start", TimeMsg, late.append)       # a late subscriber gets it too
        time.sleep(1.0)
        self.assertEqual([m.data for m in late], [start])
        done = self.wait_status("start_tool: readiness", lambda st: st.level == st.OK)
        self.assertIsNotNone(done, "no OK from the start tool on /diagnostics after the start")
        self.assertIn("start published", done.message)
        # it said why it waited: robot 2's covariance, robot 4's silence
        text = " ".join(m.msg for m in self.logs if m.name == "/start_tool")
        self.assertIn("robot%d not localized" % self.ids[1], text)
        self.assertIn("robot%d no ekf/odom yet" % self.ids[-1], text)

    def test_stop_tool_latches_the_stop(self):
        """``rosrun agv_bringup stop``: /experiment/stop latched, so a controller (re)started later gets it
        too (the controllers' zero-and-hold is agv_apf_control's control_node rostest)."""
        stops = []
        sub = rospy.Subscriber("/experiment/stop", TimeMsg, lambda m: stops.append((rospy.Time.now(), m.data)))
        deadline = time.monotonic() + 20.0
        while not stops and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertTrue(stops, "no latched /experiment/stop from the stop tool")
        received, stamp = stops[0]
        self.assertLessEqual(stamp, received)
        self.assertEqual(sub.impl.connections[0].header["callerid"], "/stop_tool")

    def test_watchdog_names_each_silent_driver_topic(self):
        deadline = time.monotonic() + 10.0
        wanted = {"/robot1/camera/color/image_raw", "/robot1/wheel_ticks", "/robot1/platform/joint_states"}
        while time.monotonic() < deadline:
            errors = [m.msg for m in self.logs if m.name == "/robot1/driver_watchdog" and m.level == Log.ERROR]
            if all(any(t in e for e in errors) for t in wanted):
                break
            time.sleep(0.2)
        self.assertTrue(all(any(t in e for e in errors) for t in wanted), errors)
        st = self.wait_status("robot1/driver_watchdog: watchdog", lambda st: st.level == st.ERROR)
        self.assertIsNotNone(st, "no ERROR from the watchdog on /diagnostics")
        for topic in ("camera/color/image_raw", "wheel_ticks", "platform/joint_states"):
            self.assertIn(topic, st.message)

    def test_base_adapter_integrates_a_base_odometry_into_wheel_ticks(self):
        ticks = []
        sub = rospy.Subscriber("/robot2/wheel_ticks", WheelTicks, ticks.append)
        pub = rospy.Publisher("/robot2/base/odom", Odometry, queue_size=100)
        deadline = time.monotonic() + 30.0       # both links up before the first odometry (a loaded
        while (pub.get_num_connections() == 0 or sub.get_num_connections() == 0) and \
                time.monotonic() < deadline:     # machine takes seconds to connect)
            time.sleep(0.1)
        t0 = rospy.Time.now()
        name = "robot2/base_adapter: base"
        for k in range(51):                       # 0.1 m/s straight for 1 s, stamped 50 Hz
            msg = Odometry()
            msg.header.stamp = t0 + rospy.Duration.from_sec(0.02 * k)
            msg.twist.twist.linear.x = 0.1
            pub.publish(msg)
            time.sleep(0.02)
        deadline = time.monotonic() + 10.0
        while len(ticks) <= 40 and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.5)                          # the last ticks of the burst
        self.assertGreater(len(ticks), 40)
        hw = config.robot_from_dict(rospy.get_param("/robot2/robot"))
        expected = 0.1 / hw.drive.wheel_radius_m / (2 * 3.141592653589793) * hw.drive.ticks_per_revolution
        self.assertAlmostEqual(ticks[-1].left, expected, delta=2)
        self.assertEqual(ticks[-1].left, ticks[-1].right)
        self.assertEqual(ticks[-1].header.stamp, t0 + rospy.Duration.from_sec(1.0))
        # /diagnostics: the burst's rates in and out, then WARN once base/odom is silent beyond max_gap_s

        def rate(st, key):
            return float(dict((kv.key, kv.value) for kv in st.values).get(key, 0.0))
        busy = [st for st in self.statuses(name, t0) if rate(st, "in/base/odom/rate_hz") > 0.0]
        self.assertTrue(busy, "no base_adapter status with the base/odom rate: %r" % self.statuses(name)[-1:])
        self.assertTrue(any(rate(st, "out/wheel_ticks/rate_hz") > 0.0 for st in busy))
        stale = self.wait_status(name, lambda st: st.level == st.WARN and "base/odom" in st.message, since=t0)
        self.assertIsNotNone(stale, "base_adapter not WARN after its input stopped")


if __name__ == "__main__":
    rostest.rosrun("agv_lab", "real_run_tools", RealRunTools)
