#!/usr/bin/env python3
"""rviz under Xvfb with a running simulation: the screenshot shows the robots (not a blank window)."""
import os
import subprocess
import sys
import time
import unittest

import cv2
import numpy as np
import rosgraph
import rospy
import rostest


from agv_common import config

from agv_lab.ros_node import PALETTE

HUE_TOLERANCE = 8            # OpenCV hue units (0..180)
MIN_PIXELS = 300             # pixels of a robot's colour that make its markers "visible"


def robot_hue(rid):
    """OpenCV hue of robot rid's marker colour."""
    rgb = np.uint8([[[int(255 * c) for c in PALETTE[rid - 1][:3]]]])
    return int(cv2.cvtColor(rgb[:, :, ::-1], cv2.COLOR_BGR2HSV)[0, 0, 0])


def rviz_subscribes(topic):
    _, subs, _ = rosgraph.Master("/test").getSystemState()
    return any("/rviz" in node for name, nodes in subs if name == topic for node in nodes)


class RvizScreenshot(unittest.TestCase):
    def test_screenshot_shows_the_robots(self):
        rospy.init_node("test_rviz_screenshot")
        deadline = time.monotonic() + rospy.get_param("~wall_timeout_s")
        sim_time = rospy.get_param("~sim_time_s")
        while time.monotonic() < deadline and (rospy.Time.now().to_sec() < sim_time
                                               or not rospy.has_param("/xvfb_display")
                                               or not rviz_subscribes("/viz/markers")):
            time.sleep(0.5)
        self.assertGreaterEqual(rospy.Time.now().to_sec(), sim_time, "the simulation did not reach t=%.0f s" % sim_time)
        self.assertTrue(rviz_subscribes("/viz/markers"), "rviz never subscribed")
        time.sleep(3.0)        # a few rviz frames with the markers
        path = rospy.get_param("~screenshot")
        env = dict(os.environ, DISPLAY=rospy.get_param("/xvfb_display"))
        subprocess.check_call(["import", "-window", "root", "png:" + path], env=env)
        image = cv2.imread(path)
        self.assertEqual(image.shape[:2], (720, 1100))
        self.assertGreater(float(image.std()), 10.0, "a uniform (blank) screen")
        hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV).astype(int)
        vivid = (hsv[:, :, 1] > 100) & (hsv[:, :, 2] > 80)
        for rid in sorted(r.id for r in config.scenario_from_dict(rospy.get_param("/scenario")).robots):
            dh = np.abs(hsv[:, :, 0] - robot_hue(rid))
            count = int(np.count_nonzero(vivid & (np.minimum(dh, 180 - dh) <= HUE_TOLERANCE)))
            rospy.loginfo("robot%d: %d pixels of its colour", rid, count)
            self.assertGreater(count, MIN_PIXELS, "robot%d's markers are not in the picture" % rid)


if __name__ == "__main__":
    rostest.rosrun("agv_lab", "rviz_screenshot", RvizScreenshot, sys.argv)
