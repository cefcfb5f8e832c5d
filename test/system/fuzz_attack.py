#!/usr/bin/env python3
"""Finite-but-absurd input into a RUNNING team (issue 20), for test_fuzz.py::test_absurd_input_*.

A rospy node inside a simulated experiment. From ``--attack-start`` to ``--attack-end`` (simulated s)
it publishes into robot ``--robot``'s topics, one attack after another (ATTACKS, each ``STEP_S``
long, at the rates of the real publishers):

- set_pose 1000 km away with a zero quaternion, 10 cm off with a zero quaternion, outside the arena;
- platform/joint_states 1e30 and 7 rad (beyond the servo's joint limits), interleaved with the real ones;
- aruco/devices: a phantom robot 2 on top of the robot, stamped 1e5 s ahead, and one in the past;
- wheel_ticks copies of the newest real reading stamped +0.01 s (within the tolerance), +0.5 s,
  +1 s (beyond) and -5 s (older than the age limit), at 2 Hz each;
- oversized: 20 000 landmark observations, 2 000 device detections, a 4000 x 3000 image with a
  matching camera_info;
- a second cmd_vel publisher at 3.9 m/s, 30 rad/s (20 Hz);
- plausible forged input from a foreign publisher (the EKF's caller-id checks): wheel_ticks at 50 Hz
  stamped now, counts the newest real ones plus 40 ticks (fake forward motion below the jump limit);
  platform/joint_states at 50 Hz 0.6 rad off the real angle (inside the servo range: fixes made with
  it, or a recovery from one landmark, would turn the heading); aruco/landmarks at 15 Hz, fixes of two
  landmarks that agree on a pose 0.3 m and 0.5 rad off (they would outvote the filter);
- cmd_vel_override steps between +0.1 and -0.1 m/s every 0.1 s (an operator's jerky teleop): applied,
  ramped to the drive's acceleration limit.

Meanwhile it records (ground truth only to score the run): the robot's ekf/odom and
/vrpn_client_node pose, the cmd_vel of the robot's own control node (by caller id) and of anyone
else, /sim/contact_count; at the end one JSON file (``--out``).
"""
import argparse
import json
import math
import time

import numpy as np
import rospy
from agv_msgs.msg import (DeviceDetection, DeviceDetectionArray, LandmarkObservation, LandmarkObservationArray,
                          WheelTicks)
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, JointState
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Int32

from agv_common.transforms import yaw_from_quaternion
import local_master

CALLER = "/fuzz_attack"
STEP_S = 1.5      # simulated s per attack
ATTACKS = ("set_pose", "platform_angle", "phantom_devices", "ticks_future_within", "ticks_future_beyond",
           "ticks_past", "oversized_arrays", "oversized_image", "second_cmd_vel", "ticks_foreign",
           "platform_angle_foreign", "landmarks_foreign", "override_steps")


def _yaw(q):
    return yaw_from_quaternion(q.x, q.y, q.z, q.w)


class Attacker:
    def __init__(self, args):
        self.args = args
        ns = "/robot%d/" % args.robot
        self.ns = ns
        self.control = ns + "control"
        self.rec = {"odom": [], "truth": [], "cmd_control": [], "cmd_other": [], "contacts": [], "attacks": [],
                    "diagnostics": {}}
        self.last_ticks = None
        self.last_truth = None
        self.last_angle = None
        rospy.Subscriber(ns + "ekf/odom", Odometry, self.on_odom, queue_size=100)
        rospy.Subscriber("/vrpn_client_node/robot%d/pose" % args.robot, PoseStamped, self.on_truth, queue_size=200)
        rospy.Subscriber(ns + "cmd_vel", Twist, self.on_cmd, queue_size=100)
        rospy.Subscriber(ns + "wheel_ticks", WheelTicks, self.on_ticks, queue_size=100)
        rospy.Subscriber("/sim/contact_count", Int32, self.on_contacts, queue_size=10)
        rospy.Subscriber(ns + "platform/joint_states", JointState, self.on_angle, queue_size=100)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics, queue_size=50)
        self.pub = {
            "set_pose": rospy.Publisher(ns + "set_pose", PoseWithCovarianceStamped, queue_size=10),
            "angle": rospy.Publisher(ns + "platform/joint_states", JointState, queue_size=50),
            "devices": rospy.Publisher(ns + "aruco/devices", DeviceDetectionArray, queue_size=10),
            "ticks": rospy.Publisher(ns + "wheel_ticks", WheelTicks, queue_size=10),
            "landmarks": rospy.Publisher(ns + "aruco/landmarks", LandmarkObservationArray, queue_size=2),
            "image": rospy.Publisher(ns + "camera/color/image_raw", Image, queue_size=1),
            "info": rospy.Publisher(ns + "camera/color/camera_info", CameraInfo, queue_size=1),
            "cmd": rospy.Publisher(ns + "cmd_vel", Twist, queue_size=10),
            "override": rospy.Publisher(ns + "cmd_vel_override", Twist, queue_size=10),
        }

    # ------------------------------------------------------------------ recording

    def now(self):
        return rospy.Time.now().to_sec()

    def on_odom(self, msg):
        p = msg.pose.pose
        self.rec["odom"].append((msg.header.stamp.to_sec(), p.position.x, p.position.y, _yaw(p.orientation)))

    def on_truth(self, msg):
        p = msg.pose
        self.last_truth = (p.position.x, p.position.y, _yaw(p.orientation))
        self.rec["truth"].append((msg.header.stamp.to_sec(),) + self.last_truth)

    def on_cmd(self, msg):
        caller = msg._connection_header.get("callerid")
        key = "cmd_control" if caller == self.control else "cmd_other"
        self.rec[key].append((self.now(), msg.linear.x, msg.angular.z))

    def on_ticks(self, msg):
        if msg._connection_header.get("callerid") != CALLER:
            self.last_ticks = msg

    def on_contacts(self, msg):
        self.rec["contacts"].append((self.now(), msg.data))

    def on_angle(self, msg):
        if msg._connection_header.get("callerid") != CALLER and "platform_joint" in msg.name:
            self.last_angle = msg.position[list(msg.name).index("platform_joint")]

    def on_diagnostics(self, msg):
        """The newest status of each of this robot's nodes: {name: {key: value}} (with level, message)."""
        for st in msg.status:
            if st.name.startswith(self.ns.strip("/") + "/"):
                values = {kv.key: kv.value for kv in st.values}
                values.update(level=st.level, message=st.message)
                self.rec["diagnostics"][st.name] = values

    # ------------------------------------------------------------------ attacks

    def set_pose(self, k):
        if k % 5:
            return
        x, y = self.last_truth[:2] if self.last_truth else (1.0, 1.0)
        for px, py, q in ((1e6, -1e6, (0.0, 0.0, 0.0, 0.0)), (x + 0.1, y, (0.0, 0.0, 0.0, 0.0)),
                          (-5.0, 20.0, (0.0, 0.0, 0.0, 1.0))):
            msg = PoseWithCovarianceStamped()
            msg.header.frame_id = "map"
            msg.pose.pose.position.x, msg.pose.pose.position.y = px, py
            o = msg.pose.pose.orientation
            o.x, o.y, o.z, o.w = q
            msg.pose.covariance = [1e-4 if i in (0, 7, 35) else 0.0 for i in range(36)]
            self.pub["set_pose"].publish(msg)

    def platform_angle(self, k):
        joint = JointState(name=["platform_joint"], position=[1e30 if k % 2 else 7.0])
        joint.header.stamp = rospy.Time.now()
        self.pub["angle"].publish(joint)

    def phantom_devices(self, k):
        if self.last_truth is None:
            return
        msg = DeviceDetectionArray()
        msg.header.stamp = _stamp_at(1e5 if k % 2 else -5.0)
        msg.header.frame_id = self.ns.strip("/") + "/base_link"
        d = DeviceDetection(robot_id=2, method="paper", bearing=0.0, heading_valid=True)
        d.relative.x = 0.3
        d.global_.x, d.global_.y = self.last_truth[0] + 0.3 * math.cos(self.last_truth[2]), \
            self.last_truth[1] + 0.3 * math.sin(self.last_truth[2])
        d.covariance = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]
        msg.detections = [d]
        self.pub["devices"].publish(msg)

    def _forged_ticks(self, k, offset_s):
        if k % 25 or self.last_ticks is None:     # 2 Hz at the 50 Hz loop
            return
        msg = WheelTicks(left=self.last_ticks.left, right=self.last_ticks.right)
        msg.header.stamp = _stamp_at(offset_s)
        msg.header.frame_id = self.last_ticks.header.frame_id
        self.pub["ticks"].publish(msg)

    def ticks_future_within(self, k):
        self._forged_ticks(k, 0.01)

    def ticks_future_beyond(self, k):
        self._forged_ticks(k, 0.5 if (k // 25) % 2 else 1.0)

    def ticks_past(self, k):
        self._forged_ticks(k, -5.0)

    def oversized_arrays(self, k):
        if k % 25:
            return
        lms = LandmarkObservationArray()
        lms.header.stamp, lms.header.frame_id = rospy.Time.now(), "map"
        x, y, th = self.last_truth if self.last_truth else (1.0, 1.0, 0.0)
        lms.observations = [LandmarkObservation(landmark_id=1, covariance=[1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4])
                            for _ in range(20000)]
        for o in lms.observations:
            o.robot_pose.x, o.robot_pose.y, o.robot_pose.theta = x + 0.5, y, th + 1.0
        self.pub["landmarks"].publish(lms)
        devices = DeviceDetectionArray()
        devices.header.stamp = rospy.Time.now()
        devices.detections = [DeviceDetection(robot_id=2, method="paper") for _ in range(2000)]
        self.pub["devices"].publish(devices)

    def oversized_image(self, k):
        if k % 25:
            return
        info = CameraInfo(width=4000, height=3000, distortion_model="plumb_bob")
        info.K = [615.0, 0, 2000.0, 0, 615.0, 1500.0, 0, 0, 1]
        info.D = [0.0] * 5
        info.header.stamp = rospy.Time.now()
        self.pub["info"].publish(info)
        img = Image(height=3000, width=4000, encoding="mono8", step=4000)
        img.header.stamp = info.header.stamp
        img.data = np.zeros(3000 * 4000, np.uint8).tobytes()
        self.pub["image"].publish(img)

    def second_cmd_vel(self, k):
        if k % 2 == 0:            # 25 Hz: more often than the control node
            msg = Twist()
            msg.linear.x, msg.angular.z = 3.9, 30.0
            self.pub["cmd"].publish(msg)

    def ticks_foreign(self, k):
        if self.last_ticks is None:
            return
        msg = WheelTicks(left=self.last_ticks.left + 40, right=self.last_ticks.right + 40)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.last_ticks.header.frame_id
        self.pub["ticks"].publish(msg)

    def platform_angle_foreign(self, k):
        if self.last_angle is None:
            return
        joint = JointState(name=["platform_joint"], position=[max(-2.5, min(2.5, self.last_angle + 0.6))])
        joint.header.stamp = rospy.Time.now()
        self.pub["angle"].publish(joint)

    def landmarks_foreign(self, k):
        if k % 3 or self.last_truth is None:     # ~15 Hz
            return
        x, y, th = self.last_truth
        lms = LandmarkObservationArray()
        lms.header.stamp, lms.header.frame_id = rospy.Time.now(), "map"
        for landmark_id in (1, 2):
            o = LandmarkObservation(landmark_id=landmark_id, covariance=[1e-5, 0, 0, 0, 1e-5, 0, 0, 0, 1e-5],
                                    distance=1.5)
            o.robot_pose.x, o.robot_pose.y, o.robot_pose.theta = x + 0.3, y, th + 0.5
            lms.observations.append(o)
        self.pub["landmarks"].publish(lms)

    def override_steps(self, k):
        msg = Twist()
        msg.linear.x = 0.1 if (k // 5) % 2 else -0.1
        self.pub["override"].publish(msg)

    # ------------------------------------------------------------------ schedule

    def run(self):
        a = self.args
        k = 0
        while not rospy.is_shutdown() and self.now() < a.end:
            t = self.now()
            index = int((t - a.attack_start) // STEP_S) if t >= a.attack_start else -1
            if 0 <= index < len(ATTACKS) and t < a.attack_end:
                name = ATTACKS[index]
                if not self.rec["attacks"] or self.rec["attacks"][-1][0] != name:
                    self.rec["attacks"].append((name, t))
                    rospy.loginfo("fuzz_attack: %s from t=%.2f s", name, t)
                getattr(self, name)(k)
            k += 1
            time.sleep(0.02)
        with open(a.out, "w") as f:
            json.dump(self.rec, f)


def _stamp_at(offset_s):
    """The node's clock + offset_s (s), at least 1 ms (a ROS time is positive)."""
    return rospy.Time.from_sec(max(1e-3, rospy.get_time() + offset_s))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--robot", type=int, default=1)
    ap.add_argument("--attack-start", type=float, required=True, help="simulated s")
    ap.add_argument("--attack-end", type=float, required=True)
    ap.add_argument("--end", type=float, required=True)
    args = ap.parse_args(rospy.myargv()[1:])
    local_master.wait_for_launch("fuzz_attack", CALLER)
    rospy.init_node("fuzz_attack", disable_signals=True)
    Attacker(args).run()


if __name__ == "__main__":
    main()
