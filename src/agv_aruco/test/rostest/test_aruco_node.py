#!/usr/bin/env python3
"""rostest of aruco_node: generated frames in, both outputs checked, bad inputs survived."""
import math
import threading
import unittest

import numpy as np
import rospy
import rostest
from agv_msgs.msg import DeviceDetectionArray, LandmarkObservationArray
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, JointState

from agv_common.config import robot_from_dict, scenario_from_dict
from agv_common.transforms import quaternion_from_yaw, relative2d
from agv_sim.render import CameraRenderer

OBSERVER = (1.65, 1.2, math.pi / 2.0)
THETA_P = 0.1
OTHER = (1.3, 2.2, 0.5)            # robot 2, in front of the wall between landmarks 1 and 2


class ArucoNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_aruco_node")
        cls.hw = robot_from_dict(rospy.get_param("robot"))
        cls.renderer = CameraRenderer(cls.hw, scenario_from_dict(rospy.get_param("/scenario")))
        cls.lock = threading.Lock()
        cls.devices, cls.landmarks, cls.debug = [], [], []
        cls.pub_image = rospy.Publisher("camera/color/image_raw", Image, queue_size=1)
        cls.pub_info = rospy.Publisher("camera/color/camera_info", CameraInfo, queue_size=1, latch=True)
        cls.pub_angle = rospy.Publisher("platform/joint_states", JointState, queue_size=10)
        cls.pub_odom = rospy.Publisher("ekf/odom", Odometry, queue_size=1)
        rospy.Subscriber("aruco/devices", DeviceDetectionArray, cls.store(cls.devices))
        rospy.Subscriber("aruco/landmarks", LandmarkObservationArray, cls.store(cls.landmarks))
        cls.publish_info()
        cls.timer = rospy.Timer(rospy.Duration(0.02), cls.on_timer)
        deadline = rospy.Time.now() + rospy.Duration(20.0)
        while cls.pub_image.get_num_connections() == 0 and rospy.Time.now() < deadline:
            rospy.sleep(0.1)
        rospy.sleep(0.5)
        cls.good_image = cls.renderer.render_from_pose(OBSERVER, THETA_P, [(2, OTHER, 0.0)],
                                                       rng=np.random.default_rng(0))
        cls.empty_image = cls.renderer.render_from_pose((2.0, 1.0, -math.pi / 2), 0.0, [],
                                                        rng=np.random.default_rng(1))

    @classmethod
    def tearDownClass(cls):
        cls.timer.shutdown()

    @classmethod
    def store(cls, bucket):
        def callback(msg):
            with cls.lock:
                bucket.append(msg)
        return callback

    @classmethod
    def on_timer(cls, _event):
        angle = JointState(name=["platform_joint"], position=[THETA_P])
        angle.header.stamp = rospy.Time.now()     # as the firmware: the time of the servo reading
        cls.pub_angle.publish(angle)
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id = rospy.Time.now(), "map"
        odom.pose.pose.position.x, odom.pose.pose.position.y = OBSERVER[0], OBSERVER[1]
        q = quaternion_from_yaw(OBSERVER[2])
        o = odom.pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        cls.pub_odom.publish(odom)

    @classmethod
    def publish_info(cls, K=None, D=None, model="plumb_bob", size=None):
        cam = cls.hw.camera
        width, height = size or (cam.width_px, cam.height_px)
        info = CameraInfo(width=width, height=height, distortion_model=model)
        info.K = K if K is not None else [cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1]
        info.D = D if D is not None else list(cam.distortion)
        cls.pub_info.publish(info)
        rospy.sleep(0.6)      # camera_info and images travel on separate connections

    def send(self, gray, encoding="mono8", stamp=None, truncate=0):
        msg = Image(height=gray.shape[0], width=gray.shape[1], encoding=encoding, step=gray.shape[1])
        msg.header.stamp = stamp or rospy.Time.now()
        msg.header.frame_id = "robot1/camera_color_optical_frame"
        msg.data = gray.tobytes()[:len(gray.tobytes()) - truncate]
        self.pub_image.publish(msg)
        return msg.header.stamp

    def wait_reply(self, stamp, timeout_s=5.0):
        """The (devices, landmarks) messages with this stamp, or (None, None) after the timeout."""
        deadline = rospy.Time.now() + rospy.Duration(timeout_s)
        while rospy.Time.now() < deadline:
            with self.lock:
                dev = [m for m in self.devices if m.header.stamp == stamp]
                lms = [m for m in self.landmarks if m.header.stamp == stamp]
            if dev and lms:
                return dev[0], lms[0]
            rospy.sleep(0.02)
        return None, None

    def test_1_good_frame(self):
        dev, lms = self.wait_reply(self.send(self.good_image))
        self.assertIsNotNone(dev, "no aruco/devices for a good frame")
        self.assertEqual(dev.header.frame_id, "robot1/base_link")
        self.assertEqual(lms.header.frame_id, "map")
        self.assertEqual([d.robot_id for d in dev.detections], [2])
        d = dev.detections[0]
        truth = relative2d(OBSERVER, OTHER)
        self.assertEqual(d.method, "paper")
        self.assertLess(math.hypot(d.relative.x - truth[0], d.relative.y - truth[1]), 0.03)
        self.assertTrue(d.heading_valid)
        self.assertLess(abs(math.atan2(math.sin(d.relative.theta - truth[2]), math.cos(d.relative.theta - truth[2]))),
                        math.radians(8.0))
        self.assertLess(math.hypot(d.global_.x - OTHER[0], d.global_.y - OTHER[1]), 0.03)
        self.assertGreater(len(d.markers), 0)
        self.assertGreater(d.covariance[0], 0.0)
        ids = sorted(o.landmark_id for o in lms.observations)
        self.assertEqual(ids, [2, 3])
        for o in lms.observations:
            self.assertLess(math.hypot(o.robot_pose.x - OBSERVER[0], o.robot_pose.y - OBSERVER[1]), 0.03)
            self.assertGreater(o.distance, 1.0)

    def test_2_empty_frame_gives_empty_arrays(self):
        dev, lms = self.wait_reply(self.send(self.empty_image))
        self.assertIsNotNone(dev)
        self.assertEqual(len(dev.detections), 0)
        self.assertEqual(len(lms.observations), 0)

    def test_3_bad_inputs_are_skipped_and_the_node_survives(self):
        bad = [self.send(self.good_image, encoding="bgra8"),            # unsupported encoding
               self.send(self.good_image, truncate=7)]                   # wrong data size
        self.publish_info(K=[0.0] * 9)                                   # K all zero
        bad.append(self.send(self.good_image))
        rospy.sleep(0.5)                     # let the frame be handled before the next camera_info
        self.publish_info(D=[0.0, float("nan"), 0.0, 0.0, 0.0])          # NaN in camera_info
        bad.append(self.send(self.good_image))
        rospy.sleep(0.5)
        self.publish_info()
        good = self.send(self.good_image)
        dev, _ = self.wait_reply(good)
        self.assertIsNotNone(dev, "node stopped answering after bad input")
        old = self.send(self.good_image, stamp=good - rospy.Duration(1.0))   # older than the last
        bad.append(old)
        rospy.sleep(0.5)
        for i, stamp in enumerate(bad):
            self.assertEqual(self.wait_reply(stamp, timeout_s=0.3), (None, None), "bad frame %d answered" % i)
        dev, _ = self.wait_reply(self.send(self.good_image))
        self.assertIsNotNone(dev)
        self.assertEqual([d.robot_id for d in dev.detections], [2])

    def test_5_implausible_input_of_issue_20(self):
        """Refused: an unknown distortion model, a 4000 x 3000 frame (with matching camera_info), a frame
        stamped 1e5 s ahead; a platform angle of 1e30 is ignored (the fixes keep using the servo's angle)."""
        bad = []
        self.publish_info(D=[0.1, 0.0, 0.0, 0.0], model="kannala_brandt")
        bad.append(self.send(self.good_image))
        rospy.sleep(0.5)
        self.publish_info(size=(4000, 3000))
        bad.append(self.send(np.zeros((3000, 4000), np.uint8)))
        rospy.sleep(1.0)
        self.publish_info()
        bad.append(self.send(self.good_image, stamp=rospy.Time.now() + rospy.Duration(1e5)))
        rospy.sleep(0.5)
        for i, stamp in enumerate(bad):
            self.assertEqual(self.wait_reply(stamp, timeout_s=0.3), (None, None), "implausible frame %d answered" % i)
        for _ in range(5):
            bad = JointState(name=["platform_joint"], position=[1e30])
            bad.header.stamp = rospy.Time.now()
            self.pub_angle.publish(bad)
        rospy.sleep(0.1)
        dev, lms = self.wait_reply(self.send(self.good_image))
        self.assertIsNotNone(dev, "node stopped answering after implausible input")
        self.assertEqual(sorted(o.landmark_id for o in lms.observations), [2, 3])
        for o in lms.observations:   # computed with theta_p = 0.1, not 1e30
            self.assertLess(math.hypot(o.robot_pose.x - OBSERVER[0], o.robot_pose.y - OBSERVER[1]), 0.03)
        # equidistant through OpenCV's fisheye model: with zero coefficients the same answer
        self.publish_info(D=[0.0, 0.0, 0.0, 0.0], model="equidistant")
        dev, lms = self.wait_reply(self.send(self.good_image))
        self.publish_info()
        self.assertIsNotNone(dev, "no answer with an equidistant camera_info")
        self.assertEqual(sorted(o.landmark_id for o in lms.observations), [2, 3])

    def test_4_debug_image_only_while_subscribed(self):
        got = []
        sub = rospy.Subscriber("aruco/debug_image", Image, got.append)
        deadline = rospy.Time.now() + rospy.Duration(5.0)
        while sub.get_num_connections() == 0 and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        rospy.sleep(0.3)
        self.wait_reply(self.send(self.good_image))
        rospy.sleep(0.3)
        self.assertTrue(got, "no debug image while subscribed")
        self.assertEqual((got[0].encoding, got[0].width, got[0].height), ("bgr8", 640, 480))
        sub.unregister()


if __name__ == "__main__":
    rostest.rosrun("agv_aruco", "aruco_node_io", ArucoNodeTest)
