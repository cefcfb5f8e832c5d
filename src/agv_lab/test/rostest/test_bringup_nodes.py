#!/usr/bin/env python3
"""The experiment and markers nodes of agv_lab, driven by fake messages and a fake /clock."""
import math
import sys
import threading
import time
import unittest

import rosgraph_msgs.msg
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from std_msgs.msg import Time as TimeMsg
from visualization_msgs.msg import MarkerArray

from agv_common import config
from agv_common.transforms import quaternion_from_yaw

SIM_STEP_S = 0.05      # simulated time per clock tick


class BringupNodes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_bringup_nodes")
        cls.clock_pub = rospy.Publisher("/clock", rosgraph_msgs.msg.Clock, queue_size=10)
        cls.sim_s = 0.0
        cls.stop = False
        cls.clock_thread = threading.Thread(target=cls.run_clock, daemon=True)
        cls.clock_thread.start()
        cls.scenario = config.scenario_from_dict(rospy.get_param("/scenario"))

    @classmethod
    def run_clock(cls):
        while not cls.stop and not rospy.is_shutdown():
            cls.sim_s += SIM_STEP_S
            cls.clock_pub.publish(rosgraph_msgs.msg.Clock(clock=rospy.Time.from_sec(cls.sim_s)))
            time.sleep(0.01)

    def wait_for(self, predicate, timeout_s=20.0):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not predicate():
            time.sleep(0.05)
        return predicate()

    def test_start_signal_at_the_scenarios_start_time(self):
        got = []
        sub = rospy.Subscriber("/experiment/start", TimeMsg, got.append)
        self.assertTrue(self.wait_for(lambda: len(got) > 0), "no /experiment/start")
        self.assertAlmostEqual(got[0].data.to_sec(), self.scenario.start_time_s, places=6)
        self.assertGreaterEqual(self.sim_s, self.scenario.start_time_s)
        late = []
        rospy.Subscriber("/experiment/start", TimeMsg, late.append)      # latched: a late subscriber gets it
        self.assertTrue(self.wait_for(lambda: len(late) > 0, 5.0))
        sub.unregister()

    def test_markers_draw_activation_circles_at_the_ekf_pose(self):
        arrays = []
        rospy.Subscriber("/viz/markers", MarkerArray, arrays.append)
        pub = rospy.Publisher("/robot1/ekf/odom", Odometry, queue_size=10)
        self.assertTrue(self.wait_for(lambda: pub.get_num_connections() > 0))
        for k in range(5):
            odom = Odometry()
            odom.header.stamp = rospy.Time.now()
            odom.pose.pose.position.x, odom.pose.pose.position.y = 1.0 + 0.1 * k, 2.0
            q = quaternion_from_yaw(0.0)
            o = odom.pose.pose.orientation
            o.x, o.y, o.z, o.w = q
            pub.publish(odom)
            time.sleep(0.05)

        def circles():
            if not arrays:
                return {}
            return {m.ns: m for m in arrays[-1].markers if m.id == 1 and m.ns.startswith("activation")}
        self.assertTrue(self.wait_for(lambda: len(circles()) == 2), "no activation circles")
        for ns, radius in (("activation_r", 0.45), ("activation_R", 1.0)):
            pts = circles()[ns].points
            for p in pts:
                self.assertAlmostEqual(math.hypot(p.x - 1.4, p.y - 2.0), radius, places=5)
        path = [m for m in arrays[-1].markers if m.ns == "ekf_path" and m.id == 1][0]
        self.assertEqual(len(path.points), 5)
        self.assertAlmostEqual(path.points[-1].x, 1.4, places=6)

    def test_both_nodes_report_on_diagnostics(self):
        """experiment_node's run (phase, simulated time) and markers_node's rates are on /diagnostics."""
        seen = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda msg: seen.update({s.name: s for s in msg.status}))
        self.assertTrue(self.wait_for(lambda: {"experiment: run", "markers: markers"} <= set(seen)),
                        "statuses seen: %s" % sorted(seen))
        self.assertTrue(self.wait_for(lambda: seen["experiment: run"].message in ("running", "ended")))
        run = {kv.key: kv.value for kv in seen["experiment: run"].values}
        self.assertGreater(float(run["t_s"]), 0.0)
        markers = {kv.key: kv.value for kv in seen["markers: markers"].values}
        self.assertIn("out//viz/markers/rate_hz", markers)


if __name__ == "__main__":
    rostest.rosrun("agv_lab", "bringup_nodes", BringupNodes, sys.argv)
