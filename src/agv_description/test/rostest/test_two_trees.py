#!/usr/bin/env python3
"""Two robot descriptions (robot1, robot2) form two TF trees joined only at map, with the URDF's geometry."""
import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
import yaml
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import JointState

from agv_common.transforms import T_from_pose2d, quaternion_from_yaw

from agv_description.urdf_model import UrdfModel

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.join(HERE, "..", "..", "urdf", "agv.urdf")
BASES = {1: (0.5, 1.2, 0.3), 2: (3.5, 1.9, math.pi)}     # map -> base_link poses given by the test (m, rad)
PLATFORM = {1: 0.7, 2: -1.2}                              # platform angles (rad)


def _tf(parent, child, pose):
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
    q = quaternion_from_yaw(pose[2])
    t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
    return t


def _matrix(tf):
    tr, q = tf.transform.translation, tf.transform.rotation
    x, y, z, w = q.x, q.y, q.z, q.w
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [tr.x, tr.y, tr.z]
    return T


class TwoTrees(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_two_trees")
        cls.static = tf2_ros.StaticTransformBroadcaster()
        transforms = []
        for rid, base in BASES.items():
            transforms.append(_tf("map", "robot%d/odom" % rid, (0.0, 0.0, 0.0)))
            transforms.append(_tf("robot%d/odom" % rid, "robot%d/base_link" % rid, base))
        cls.static.sendTransform(transforms)
        cls.pubs = {rid: rospy.Publisher("/robot%d/platform/joint_states" % rid, JointState,
                                    queue_size=1) for rid in BASES}
        cls.timer = rospy.Timer(rospy.Duration(0.05), cls.publish_angles)
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.model = UrdfModel(URDF)

    @classmethod
    def publish_angles(cls, _event):
        for rid, pub in cls.pubs.items():
            joint = JointState(name=["platform_joint"], position=[PLATFORM[rid]])
            joint.header.stamp = rospy.Time.now()
            pub.publish(joint)

    def lookup(self, target, source):
        return self.buffer.lookup_transform(target, source, rospy.Time(0), rospy.Duration(20.0))

    def test_camera_frames_in_map_follow_urdf_and_platform_angle(self):
        rospy.sleep(1.0)     # let joint_states with the test's angles reach robot_state_publisher
        for rid, base in BASES.items():
            tf = self.lookup("map", "robot%d/camera_color_optical_frame" % rid)
            expected = T_from_pose2d(base) @ self.model.T("base_link", "camera_color_optical_frame",
                                                          {"platform_joint": PLATFORM[rid]})
            self.assertTrue(np.allclose(_matrix(tf), expected, atol=1e-4), "robot%d camera pose differs" % rid)

    def test_each_tree_is_its_own_below_map(self):
        self.lookup("map", "robot2/camera_color_optical_frame")
        self.lookup("map", "robot1/camera_color_optical_frame")
        frames = yaml.safe_load(self.buffer.all_frames_as_yaml())
        for rid in BASES:
            other = 3 - rid
            for link in self.model.link_names():
                name = "robot%d/%s" % (rid, link)
                self.assertIn(name, frames, name + " missing")
                chain, frame = [], name
                while frame in frames:
                    frame = frames[frame]["parent"]
                    chain.append(frame)
                self.assertEqual(chain[-1], "map")
                self.assertFalse(any(f.startswith("robot%d/" % other) for f in chain), name + " in the other tree")
        self.assertNotIn("base_link", frames)     # no unprefixed frame escapes a namespace


if __name__ == "__main__":
    rostest.rosrun("agv_description", "two_trees", TwoTrees, sys.argv)
